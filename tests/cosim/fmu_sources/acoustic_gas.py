"""Test stand-in for the fluid FMU: a semi-infinite acoustic gas in front of a piston.

The pressure on a piston moving with velocity v into a gas at rest is, to first order in v,
p = p0 + Z v with the acoustic impedance Z = rho0 c0 (a plane wave leaves the piston and never
returns). Coupled to a mass-spring-damper through force = -A (p - p_ambient) this is a damped
oscillator with damping c + A Z: an exact solution for the master's tests, with no SPH inside.

Input timing follows the project's fluid FMU contract: the wall moves linearly between the
inputs set before the previous and the current doStep. ``wall_work`` is the work done on the
gas by the wall, integral of p v dt, exact for that linear motion. ``fail_at`` makes doStep
fail (returning an error) once the step starts at or after that time: a mid-run FMU failure.
``raise_at`` makes doStep raise instead, a Python exception that reaches pythonfmu (fmi2Fatal).

``mean_wall_pressure`` is the pressure's exact mean over the last step. ``jump_pressure`` is added
to the pressure from ``jump_time`` on: a load that jumps inside a step (a shock reaching the
piston), whose exact impulse the mean reports and the end value does not. ``OUTPUTS`` lists the
outputs registered (a copy without ``mean_wall_pressure`` is a fluid FMU without that output).
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, String
from pythonfmu.enums import Fmi2Status

OUTPUTS = ("wall_pressure", "wall_work", "mean_wall_pressure")


class acoustic_gas(Fmi2Slave):
    author = "fsi-fmi tests"
    description = "acoustic piston load p = p0 + Z v"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.wall_displacement = 0.0
        self.wall_velocity = 0.0
        self.wall_pressure = 0.0
        self.wall_work = 0.0
        self.mean_wall_pressure = 0.0
        self.jump_pressure = 0.0
        self.jump_time = 1.0e30
        self.p0 = 1.0e5
        self.impedance = 400.0
        self.fail_at = 1.0e30
        self.raise_at = 1.0e30
        self.snapshot_times = ""
        self.snapshot_file = ""
        self.config = "{}"
        self._v_start = 0.0
        for name in ("wall_displacement", "wall_velocity"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in OUTPUTS:
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        for name in ("p0", "impedance", "fail_at", "raise_at", "jump_pressure", "jump_time"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        for name in ("snapshot_times", "snapshot_file", "config"):
            self.register_variable(String(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def exit_initialization_mode(self):
        self._v_start = self.wall_velocity
        self.wall_pressure = self.mean_wall_pressure = self._jump(0.0) + self.p0 + self.impedance * self.wall_velocity

    def _jump(self, t):
        return self.jump_pressure if t >= self.jump_time else 0.0

    def do_step(self, current_time, step_size):
        if current_time >= self.raise_at:
            raise RuntimeError(f"acoustic_gas: forced exception at t = {current_time}")
        if current_time >= self.fail_at:
            self.log(f"acoustic_gas: forced failure at t = {current_time}", status=Fmi2Status.error)
            return False
        v0, v1 = self._v_start, self.wall_velocity
        mean_v, mean_v2 = 0.5 * (v0 + v1), (v0 * v0 + v0 * v1 + v1 * v1) / 3.0
        self.wall_work += step_size * (self.p0 * mean_v + self.impedance * mean_v2)
        t1 = current_time + step_size
        # the part of the step after the jump, and the mean velocity over it (v linear in t)
        after = min(step_size, max(0.0, t1 - self.jump_time)) if self.jump_pressure else 0.0
        if after > 0.0:
            v_jump = v1 - (v1 - v0) * after / step_size
            self.wall_work += self.jump_pressure * after * 0.5 * (v_jump + v1)
        self.mean_wall_pressure = self.p0 + self.impedance * mean_v + self.jump_pressure * after / step_size
        self.wall_pressure = self.p0 + self.impedance * v1 + self._jump(t1)
        self._v_start = v1
        return True

    def _get_fmu_state(self):
        return {
            "v_start": self._v_start,
            "work": self.wall_work,
            "p": self.wall_pressure,
            "mean": self.mean_wall_pressure,
            "q": self.wall_displacement,
            "v": self.wall_velocity,
        }

    def _set_fmu_state(self, state):
        self._v_start, self.wall_work, self.wall_pressure = state["v_start"], state["work"], state["p"]
        self.mean_wall_pressure = state["mean"]
        self.wall_displacement, self.wall_velocity = state["q"], state["v"]
