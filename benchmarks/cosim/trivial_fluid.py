"""A trivial fluid FMU for the overhead benchmark: p = p0 + Z v, nothing else."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, String


class trivial_fluid(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.wall_displacement = self.wall_velocity = 0.0
        self.wall_pressure = 1.0e5
        self.config = self.snapshot_times = self.snapshot_file = ""
        for name in ("wall_displacement", "wall_velocity"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(Real("wall_pressure", causality=Fmi2Causality.output))
        for name in ("config", "snapshot_times", "snapshot_file"):
            self.register_variable(String(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        self.wall_pressure = 1.0e5 + 400.0 * self.wall_velocity
        return True
