"""Test stand-in for the structure FMU: m q'' + c q' + k q = F(t), integrated exactly.

The force over a doStep is linear between the value remembered from the previous step (or
initialisation) and the value set for this step — the project's structure FMU contract — or
held at the new value (``hold_constant`` = true, the FMI default). For a load linear in time the
step is exact (matrix exponential of the system augmented with F and dF/dt), so any error in a
coupled run is the coupling scheme's own. The state is four floats: save/restore is exact.
"""

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from scipy.linalg import expm


class exact_oscillator(Fmi2Slave):
    author = "fsi-fmi tests"
    description = "exactly integrated mass-spring-damper"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.force = 0.0
        self.displacement = 0.0
        self.velocity = 0.0
        self.acceleration = 0.0
        self.mass, self.damping, self.stiffness = 0.5, 0.01, 1.0e5
        self.x0, self.v0 = 0.0, 0.0
        self.hold_constant = False
        self._force_start = 0.0
        self._cache = {}
        self.register_variable(Real("force", causality=Fmi2Causality.input))
        for name in ("displacement", "velocity", "acceleration"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        for name in ("mass", "damping", "stiffness", "x0", "v0"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(
            Boolean("hold_constant", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable)
        )

    def exit_initialization_mode(self):
        self.displacement, self.velocity = self.x0, self.v0
        self._force_start = self.force
        self.acceleration = (self.force - self.damping * self.v0 - self.stiffness * self.x0) / self.mass

    def _propagator(self, h):
        if h not in self._cache:
            m, c, k = self.mass, self.damping, self.stiffness
            a = np.zeros((4, 4))
            a[0, 1] = 1.0
            a[1] = [-k / m, -c / m, 1.0 / m, 0.0]
            a[2, 3] = 1.0
            self._cache[h] = expm(a * h)
        return self._cache[h]

    def do_step(self, current_time, step_size):
        f0 = self.force if self.hold_constant else self._force_start
        f1 = self.force
        y = self._propagator(step_size) @ np.array([self.displacement, self.velocity, f0, (f1 - f0) / step_size])
        self.displacement, self.velocity = float(y[0]), float(y[1])
        self.acceleration = (f1 - self.damping * self.velocity - self.stiffness * self.displacement) / self.mass
        self._force_start = f1
        return True

    def _get_fmu_state(self):
        return {
            "q": self.displacement,
            "v": self.velocity,
            "a": self.acceleration,
            "f": self.force,
            "f0": self._force_start,
        }

    def _set_fmu_state(self, state):
        self.displacement, self.velocity, self.acceleration = state["q"], state["v"], state["a"]
        self.force, self._force_start = state["f"], state["f0"]
