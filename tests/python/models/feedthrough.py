"""Every output is an input read back, with no state: what a master sets at a communication point is
what it reads there. `t` is the end of the last step, so that a result shows where the master put
its communication points."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Feedthrough(Fmi2Slave):
    description = "Outputs equal to the inputs (direct feedthrough)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real_in, self.real_discrete_in, self.t = 0.0, 0.0, 0.0
        self.register_variable(Real("real_in", causality=Fmi2Causality.input))
        self.register_variable(Real("real_discrete_in", causality=Fmi2Causality.input,
                                    variability=Fmi2Variability.discrete))
        self.register_variable(Real("real_out", causality=Fmi2Causality.output, getter=lambda: self.real_in))
        self.register_variable(Real("real_discrete_out", causality=Fmi2Causality.output,
                                    variability=Fmi2Variability.discrete, getter=lambda: self.real_discrete_in))
        self.register_variable(Real("t", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.t = current_time + step_size
        return True
