"""A counter that goes up by one every step and ends the simulation itself once t + h would pass
`end`: that step returns fmi2Discard without stepping, and fmi2GetBooleanStatus(fmi2Terminated) is
true (what the Reference FMU Stair does at t = 9 s)."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class Stair(Fmi2Slave):
    description = "A counter that ends the simulation itself"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.counter, self.end = 1, 1.0
        self.register_variable(Real("end", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Integer("counter", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))

    def do_step(self, current_time, step_size):
        if current_time + step_size > self.end + 1e-9:
            self.log(f"the stair ends at {self.end}")
            return False
        self.counter += 1
        return True
