"""The coupling error of a run, estimated as it goes: the interface displacement and force errors
the partitioned scheme makes against the same two solvers coupled exactly.

**The defect.** After every coupling step the strategy reports what its step left inconsistent
at ``t_{n+1}`` (:meth:`cosim.strategies.Strategy.interface_defect`): the wall velocity the fluid
was given minus the structure's velocity, ``dv`` (an explicit scheme's predictor against the
corrected state; the implicit scheme's last correction), and the force the structure was given
minus the force the fluid made, ``dF`` (a held or lagged force; the implicit force residual).
Had the fluid followed the structure, its force would have differed by ``Z_F dv``, with
``Z_F = dF/dv = -|a_F a_v| rho c`` the gas's acoustic impedance on the piston (``a_F``, ``a_v``
the factors of the force and wall-velocity connections; ``rho c`` from the wall pressure along the
isentrope of the gas next to the piston: ``rho = rho_0 (p / p_0)^(1/gamma)``, ``c^2 = gamma p / rho``,
the impedance of van Brummelen's added mass, :mod:`cosim.stability`; with ``rho`` the gas density
at the wall instead when the fluid reports it, its output ``wall_density``: behind a strong shock
the gas is far off the initial isentrope). So the force the structure
felt was wrong by the defect

    D(t) = dF(t) + Z_F dv(t),

at the communication points, linear between them as the exchanged data are (the force given at
the start of a step is the previous end for an FMU ramping its input, the step's own otherwise),
plus, over each step, a constant: the mean of the force the structure was given minus the
fluid's force over the step that this linear interpolation of the communication points leaves out.

- **From the impulses** (a fluid FMU with the output ``mean_wall_pressure``): the step's mean
  force defect is known, ``(I_S - I_F) / h``, with ``I_S`` the impulse the structure was given under
  the strategy's ramp or hold (over its sub-steps) and ``I_F`` the impulse the fluid delivered over
  its own sub-steps (:class:`cosim.coupled.CoupledSystem`, ``impulse_structure``,
  ``impulse_fluid``); the constant is that minus the mean of the linear interpolation. It holds
  whatever the force does inside the step: a shock reaching the piston at ``theta h`` inside the
  step with a jump ``J`` gives ``J (theta - 1/2)``, the wrong impulse of exchanging the force at
  communication points. The fluid's force answers the wall path it was given, so what that path
  leaves out of the structure's motion inside the step is added through the impedance: for a
  wall moving linearly in velocity between the points it is given, ``Z_F`` times the structure's
  velocity's second difference over 12 (a sub-cycled fluid's own factor); for the Hermite path
  (the cubic through both positions and velocities) none, to second order.
- **From the curvature** (a fluid FMU without it): the error of ramping a curved force linearly,
  ``(F_{n+1} - 2 F_n + F_{n-1}) / 12``, the mean of chord minus curve, from the fluid's forces (a
  sub-cycled strategy's own factor in place of 1/12). A force that jumps inside a step is not seen.

**The error it causes.** Linearised about the run, the error ``e = q - q_exact`` of the piston
of the seed paper's eq. (28), ``m q'' + c q' + k (q - r) + k3 (q - r)^3 = F``, driven by that
force error, with the gas's answer to the error's own motion (``Z_F e'``), obeys

    m e'' + (c - Z_F) e' + (k + 3 k3 (q - r)^2) e = D(t),   e(t_0) = e'(t_0) = 0,

which the estimator integrates over every step (Crank–Nicolson, sub-stepped so that each
sub-step resolves the error's fastest time scale). Its estimates: the displacement error ``e``
and the error of the force the structure was given, ``D + Z_F e'``, per step; the largest of
each over the run.

What the model leaves out, so what the estimate cannot see: the waves the error sends into the gas
and that come back (the tube's length), the gas's stiffness against a displaced wall, the fluid's
answer to the error's motion inside a step beyond its acoustic impedance, and the fluid's and
structure's own time-stepping errors, which are not the coupling's.
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass
from typing import Any

from .coupled import MEAN_PRESSURE, WALL_DENSITY, CoupledSystem
from .force_trend import JUMP_IMPULSE, ForceTrend, cutoff
from .results import ResultsWriter, Series

#: the fluid's optional outputs the estimate reads -> what it does without one
FLUID_OUTPUTS_READ = {
    MEAN_PRESSURE: (
        "the coupling error estimate takes the impulse the fluid delivered from the force's curvature "
        "between communication points, and does not see a force that jumps inside a step"
    ),
    WALL_DENSITY: (
        "the coupling error estimate takes the gas's impedance along the isentrope of the initial gas "
        "next to the piston, too large behind a strong shock (the gas's entropy rises across it)"
    ),
}

#: columns of the per-step series ``/coupling_error``
COLUMNS = ("time", "force_defect", "displacement", "force")
UNITS = {"force_defect": "N", "displacement": "m", "force": "N"}
#: a Crank–Nicolson sub-step of the error equation resolves this fraction of its fastest scale
RESOLUTION = 0.25
#: the fluid's wall path between the points it is given (its ``wall_motion``) -> the share of a
#: path linear in velocity's error against a curved velocity that it makes: the Hermite cubic
#: through both positions and velocities follows a velocity curved to second order
WALL_PATH_CHORD = {"linear": 1.0, "hermite": 0.0}


@dataclass(frozen=True)
class ErrorModel:
    """The linear error equation's coefficients: the structure's and the gas's next to the piston."""

    mass: float
    damping: float
    stiffness: float
    stiffness_cubic: float
    rest_position: float
    gamma: float
    density: float  #: rho_0 of the gas next to the piston at the start [kg/m3]
    pressure: float  #: p_0 there [Pa]
    coupling_factor: float  #: |a_F a_v|: [N per (Pa m/s)] of the structure's velocity

    def impedance(self, p: float, rho: float | None = None) -> float:
        """``dF/dv`` [N s/m] at wall pressure ``p``: ``-|a_F a_v| rho c``, with the gas density
        ``rho`` at the wall, or (None) along the isentrope from the start."""
        p = max(p, 1e-12 * self.pressure)
        if rho is None or not rho > 0.0:
            rho = self.density * (p / self.pressure) ** (1.0 / self.gamma)
        return -self.coupling_factor * math.sqrt(self.gamma * p * rho)


def why_not_estimated(scenario: Any, mass: float | None) -> str:
    # scenario: a cosim.scenario.Scenario (a layer above this module: typed by its use)
    """Why a run of ``scenario`` whose structure has ``mass`` (None: unknown) makes no estimate;
    ``""`` when it makes one."""
    if scenario.interface is None or not scenario.coupling.mode.moves_wall:
        return "no coupling error: the wall does not move"
    roles = {row.role: row for row in scenario.structure.parameter_roles}
    # an unmapped cubic stiffness the scene leaves at 0 is taken as 0, as the energy balance does
    unknown = [
        f"{role} (structure.parameter_names.{role})"
        for role in ("stiffness", "damping", "stiffness_cubic")
        if roles[role].fmu_name is None and (role != "stiffness_cubic" or roles[role].value != 0.0)
    ]
    if mass is None:
        unknown.insert(0, "mass (structure.parameter_names.mass)")
    return f"the master does not know the structure's {', '.join(unknown)}" if unknown else ""


def error_model(scenario: Any, mass: float | None, system: CoupledSystem) -> tuple[ErrorModel | None, str]:
    """``(model, "")`` for a two-way piston run whose structure's ``mass`` (None: unknown), damping
    and stiffness the master knows (the values the structure effects give the FMU through its
    mapped parameters), with the connections of ``system`` (a :class:`cosim.coupled.CoupledSystem`);
    else ``(None, why not)``."""
    why = why_not_estimated(scenario, mass)
    if why or mass is None:  # an unknown mass is one of the reasons
        return None, why
    roles = {row.role: row for row in scenario.structure.parameter_roles}
    region = scenario.fluid.region_at(scenario.interface.end)
    factor = abs(system.to_force.factor * system.to_wall_v.factor)
    cubic = roles["stiffness_cubic"].value if roles["stiffness_cubic"].fmu_name else 0.0
    return ErrorModel(
        mass,
        roles["damping"].value,
        roles["stiffness"].value,
        cubic,
        scenario.structure.rest_position,
        scenario.fluid.gamma,
        region.rho,
        region.p,
        factor,
    ), ""


class CouplingErrorEstimator:
    """Integrates the error equation over the run; one :meth:`step` per coupling step, before the
    step is committed (it reads the step's start values ``q, v, p, F`` and its end values)."""

    def __init__(self, model: ErrorModel, system: CoupledSystem, wall_path: str = "linear") -> None:
        if wall_path not in WALL_PATH_CHORD:
            raise ValueError(f"wall_path = {wall_path!r}: allowed are {sorted(WALL_PATH_CHORD)}")
        self.model = model
        self.wall_chord = WALL_PATH_CHORD[wall_path]
        self.force = system.force
        self.linear_hold = system.linear_hold
        #: the step's mean force defect from the impulses (the fluid reports its mean pressure)
        self.from_impulses = system.fluid_mean
        #: the impedance from the gas density at the wall (the fluid reports it)
        self.from_density = system.fluid_density
        self.e = self.w = 0.0  #: displacement error [m] and its rate [m/s]
        self.max_displacement = self.max_force = self.max_defect = 0.0
        self.t_max_displacement = self.t_max_force = system.time(0)
        self._defect_start = 0.0  #: D at t_n from the end of the step before
        self._fluid_forces = [system.force(system.p)]  #: F(p_{n-1}), F(p_n)
        self._velocities = [system.v]  #: the structure's v_{n-1}, v_n
        self._previous_step = system.H  #: h_{n-1}
        self.impedance_range = [math.inf, -math.inf]
        self.duration = system.grid.t_end - system.grid.t_start
        self.trend = ForceTrend(self._fluid_forces[0])  #: the force on the structure's time scale
        #: the displacement amplitude the last step's defect adds, the force on its trend [m]
        self.local_error = 0.0
        #: the mean displacement amplitude of the impulse error of the last step's unresolved force change [m]
        self.unresolved_error = 0.0

    def step(
        self,
        system: CoupledSystem,
        n: int,
        velocity_defect: float,
        force_defect: float,
        chord_bias: float = 1.0 / 12.0,
        wall_chord_bias: float = 1.0 / 12.0,
    ) -> tuple[float, float, float, float]:
        """Advance the error over step ``n`` given the step's defect at ``t_{n+1}``, the mean of
        the structure's force against the curved one per unit second difference (``chord_bias``,
        read when the impulses are not known) and that of the fluid's wall velocity against the
        structure's (``wall_chord_bias``, read when they are; both
        :class:`cosim.strategies.InterfaceDefect`); the step's row."""
        model = self.model
        h = system.step(n)
        z = model.impedance(system.p_end, system.rho_end if self.from_density else None)
        zmag = -z
        self.impedance_range = [min(self.impedance_range[0], zmag), max(self.impedance_range[1], zmag)]
        f_end = self.force(system.p_end)
        forces = self._fluid_forces
        velocities = self._velocities
        if self.from_impulses:
            bias = self._impulse_bias(system, h, forces[-1], f_end)
            if len(velocities) > 1 and self.wall_chord:
                wall_path = wall_chord_bias * self.wall_chord * self._second_difference(velocities, system.v_end, h)
                bias += z * wall_path
        else:
            bias = chord_bias * self._second_difference(forces, f_end, h) if len(forces) > 1 else 0.0
        forces.append(f_end)
        del forces[:-2]
        velocities.append(system.v_end)
        del velocities[:-2]
        self._previous_step = h
        d_end = force_defect + z * velocity_defect
        d_start = self._defect_start
        if not self.linear_hold:  # the structure held the step's end force from its start
            d_start += system.F_end - system.F
        rest = system.q - model.rest_position
        stiffness = model.stiffness + 3.0 * model.stiffness_cubic * rest * rest
        damping = model.damping - z
        self._integrate(h, model.mass, damping, stiffness, d_start + bias, d_end + bias)
        # the displacement amplitude this step's defect alone adds: its impulse over m and the
        # error's fastest rate (its frequency, or its decay rate when the gas damps it faster);
        # the force's curvature taken on its trend, what is left as the unresolved change
        rate = max(math.sqrt(max(stiffness, 0.0) / model.mass), damping / model.mass, 1e-300)
        unresolved = self.trend.advance(h, f_end, cutoff(model.mass, stiffness, rate, self.duration))
        trend_bias = chord_bias * self.trend.curvature * h * h
        per_impulse = h / (model.mass * rate)
        self.local_error = abs(0.5 * (d_start + d_end) + trend_bias) * per_impulse
        self.unresolved_error = JUMP_IMPULSE * unresolved * per_impulse
        self._defect_start = d_end
        t1 = system.time(n + 1)
        force_error = d_end + z * self.w
        if abs(self.e) > self.max_displacement:
            self.max_displacement, self.t_max_displacement = abs(self.e), t1
        if abs(force_error) > self.max_force:
            self.max_force, self.t_max_force = abs(force_error), t1
        self.max_defect = max(self.max_defect, abs(d_end))
        return (t1, d_end, self.e, force_error)

    def _second_difference(self, values: list[float], f_end: float, h: float) -> float:
        """``f'' h^2`` over the step from ``values`` at ``t_{n-1}, t_n`` and ``f_end`` at
        ``t_{n+1}`` (the fluid's forces, the structure's velocities): the divided difference of
        unequal steps (``h_{n-1}`` the step before), which is ``f_{n+1} - 2 f_n + f_{n-1}`` when
        they are equal."""
        before, now = values
        previous = self._previous_step
        curvature = 2.0 * ((f_end - now) / h - (now - before) / previous) / (h + previous)
        return curvature * h * h

    def _impulse_bias(self, system: CoupledSystem, h: float, f_start: float, f_end: float) -> float:
        """The step's mean force defect from the impulses, ``(I_S - I_F) / h``, minus the mean of
        its linear interpolation between the communication points (the force given to the
        structure, ramped from ``F_n`` or held at ``F_{n+1}``, minus the fluid's ``f_start`` to
        ``f_end``)."""
        given = 0.5 * (system.F + system.F_end) if self.linear_hold else system.F_end
        interpolated = given - 0.5 * (f_start + f_end)
        return (system.impulse_structure - system.impulse_fluid) / h - interpolated

    def _integrate(self, h: float, m: float, c: float, k: float, d0: float, d1: float) -> None:
        """Crank–Nicolson on ``m w' = D - c w - k e``, ``e' = w``, with ``D`` linear from d0 to d1."""
        fastest = max(c / m, math.sqrt(max(k, 0.0) / m), 1e-300)
        count = max(1, math.ceil(h * fastest / RESOLUTION))
        dt = h / count
        e, w = self.e, self.w
        # (I - dt/2 J) x_1 = (I + dt/2 J) x_0 + dt/2 (f_0 + f_1), J = [[0, 1], [-k/m, -c/m]]
        a, b = -k / m, -c / m
        half = 0.5 * dt
        det = 1.0 - half * b - half * half * a
        for i in range(count):
            f0 = (d0 + (d1 - d0) * i / count) / m
            f1 = (d0 + (d1 - d0) * (i + 1) / count) / m
            re = e + half * w
            rw = w + half * (a * e + b * w) + half * (f0 + f1)
            # solve [[1, -half], [-half a, 1 - half b]] [e, w] = [re, rw]
            e = ((1.0 - half * b) * re + half * rw) / det
            w = (rw + half * a * re) / det
        self.e, self.w = e, w

    def state(self) -> dict[str, Any]:
        """The estimator's running values, for a rolled-back step (:meth:`set_state`)."""
        return {key: copy.deepcopy(value) for key, value in vars(self).items() if key not in ("model", "force")}

    def set_state(self, state: dict[str, Any]) -> None:
        """Return to the running values of :meth:`state`."""
        vars(self).update({key: copy.deepcopy(value) for key, value in state.items()})

    def totals(self, max_abs_displacement: float | None = None) -> dict[str, Any]:
        """The run's figures, for the summary and the results file's attributes."""
        low, high = self.impedance_range
        out = {
            "max_displacement_m": self.max_displacement,
            "t_max_displacement_s": self.t_max_displacement,
            "max_force_N": self.max_force,
            "t_max_force_s": self.t_max_force,
            "final_displacement_m": self.e,
            "max_force_defect_N": self.max_defect,
            "impedance_Ns_per_m": [low, high] if low <= high else [],
        }
        if max_abs_displacement:
            out["relative_displacement"] = self.max_displacement / max_abs_displacement
        return out


class RunEstimate:
    """One run's estimate: the estimator bound to the run's strategy and to its results series
    ``/coupling_error`` (``writer``: the run's :class:`cosim.results.ResultsWriter`); ``wall_path``
    is how the fluid moves its wall between the points it is given (:data:`WALL_PATH_CHORD`)."""

    def __init__(
        self,
        scenario: Any,  # a cosim.scenario.Scenario: a layer above this module
        mass: float | None,
        system: CoupledSystem,
        strategy: Any,  # a cosim.strategies.Strategy: a sibling layer (its interface_defect)
        writer: ResultsWriter,
        wall_path: str = "linear",
    ) -> None:
        model, self.why_not = error_model(scenario, mass, system)
        self.estimator: CouplingErrorEstimator | None = None
        self.series: Series | None = None
        if model is None:
            return
        self.estimator = CouplingErrorEstimator(model, system, wall_path)
        self.series = writer.add_series("coupling_error", COLUMNS, units=UNITS)
        self.series.append((system.time(0), 0.0, 0.0, 0.0))
        self._defect_of, self._advance = strategy.interface_defect, self.estimator.step

    @property
    def active(self) -> bool:
        return self.estimator is not None

    def after_step(self, system: CoupledSystem, n: int) -> tuple[float, float, float, float]:
        """The row of step ``n``, after the strategy's step and before the master commits it."""
        defect = self._defect_of(system)
        return self._advance(system, n, defect.velocity, defect.force, defect.chord_bias, defect.wall_chord_bias)

    def totals(self, max_abs_displacement: float | None) -> dict[str, Any]:
        """The estimator's totals, or why there are none (``not_available``)."""
        if self.estimator is None:
            return {"not_available": self.why_not}
        return self.estimator.totals(max_abs_displacement)

    def write_totals(self, writer: ResultsWriter, totals: dict[str, Any]) -> None:
        """The totals as attributes of ``/coupling_error`` (lists as JSON)."""
        series = self.series
        if series is None or writer.fault is not None:
            return
        with writer.writing():
            for key, value in totals.items():
                series.group.attrs[key] = json.dumps(value) if isinstance(value, list) else value


def summary_line(totals: dict[str, Any]) -> str:
    """The run summary's line for the estimate (or why there is none)."""
    if "not_available" in totals:
        return f"  coupling error not estimated: {totals['not_available']}"
    relative = totals.get("relative_displacement")
    share = f" ({relative:.2e} of max |displacement|)" if relative is not None else ""
    return (
        f"  coupling error estimated: displacement {totals['max_displacement_m']:.3g} m{share} at "
        f"t = {totals['t_max_displacement_s']:.6g} s, force {totals['max_force_N']:.3g} N at "
        f"t = {totals['t_max_force_s']:.6g} s"
    )
