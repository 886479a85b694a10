"""A trivial structure FMU for the overhead benchmark: explicit Euler of a mass on a spring."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class trivial_structure(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.force = self.displacement = self.velocity = self.acceleration = 0.0
        self.register_variable(Real("force", causality=Fmi2Causality.input))
        for name in ("displacement", "velocity", "acceleration"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.acceleration = 2.0 * self.force - 2.0e5 * self.displacement
        self.velocity += step_size * self.acceleration
        self.displacement += step_size * self.velocity
        return True
