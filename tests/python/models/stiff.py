"""x' = -lam (x - u), one explicit Euler step per communication step: stable only for steps below
2/lam (1 ms at the default lam = 2000 1/s), so a master has to take small ones."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Stiff(Fmi2Slave):
    description = "A stiff first-order lag, explicit Euler"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.lam, self.u, self.x = 2000.0, 0.0, 0.0
        self.register_variable(Real("lam", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.x += step_size * self.lam * (self.u - self.x)
        return True
