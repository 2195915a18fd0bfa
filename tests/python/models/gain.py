"""y = k·u + w + x, with the state x' = u − x stepped by explicit Euler: y depends directly on the
inputs u and w. Two of them connected y → u both ways are an algebraic loop."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Gain(Fmi2Slave):
    description = "A direct feedthrough with a state"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k, self.u, self.w, self.x = 0.5, 0.0, 0.0, 0.0
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("w", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output, getter=lambda: self.k * self.u + self.w + self.x))
        self.register_variable(Real("x", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.x += step_size * (self.u - self.x)
        return True
