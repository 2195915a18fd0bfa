"""Every output is an input read back, with no state: what a master sets at a communication point is
what it reads there, of every FMI 2.0 type. `string_length` counts the String input's characters
(a results table holds numbers); `t` is the end of the last step, so that a result shows where the
master put its communication points."""

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String


class Feedthrough(Fmi2Slave):
    description = "Outputs equal to the inputs (direct feedthrough), of every type"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real_in, self.real_discrete_in, self.t = 0.0, 0.0, 0.0
        self.int_in, self.bool_in, self.string_in = 0, False, ""
        inp, out, discrete = Fmi2Causality.input, Fmi2Causality.output, Fmi2Variability.discrete
        self.register_variable(Real("real_in", causality=inp))
        self.register_variable(Real("real_discrete_in", causality=inp, variability=discrete))
        self.register_variable(Integer("int_in", causality=inp, variability=discrete))
        self.register_variable(Boolean("bool_in", causality=inp, variability=discrete))
        self.register_variable(String("string_in", causality=inp, variability=discrete))
        self.register_variable(Real("real_out", causality=out, getter=lambda: self.real_in))
        self.register_variable(Real("real_discrete_out", causality=out, variability=discrete,
                                    getter=lambda: self.real_discrete_in))
        self.register_variable(Integer("int_out", causality=out, variability=discrete, getter=lambda: self.int_in))
        self.register_variable(Boolean("bool_out", causality=out, variability=discrete, getter=lambda: self.bool_in))
        self.register_variable(String("string_out", causality=out, variability=discrete,
                                      getter=lambda: self.string_in))
        self.register_variable(Integer("string_length", causality=out, variability=discrete,
                                       getter=lambda: len(self.string_in)))
        self.register_variable(Real("t", causality=out))

    def do_step(self, current_time, step_size):
        self.t = current_time + step_size
        return True
