"""Coupling stability: the added-mass ratio of a scenario and the energy test of the divergence guard.

**Added-mass ratio.** Over one coupling step ``H`` a piston moving into a compressible gas drags
along the gas within an acoustic wavelength, of mass ``rho c A H`` (van Brummelen 2009, the
impedance ``rho c`` of the gas next to the piston, area ``A``). Explicit staggering hands the
structure a force computed from a wall motion it has not made yet; when ``rho c A H / m`` is of
order one the correction overshoots by more than it corrects and the staggered scheme is unstable
(``docs/measurements/hard.md`` lists the limits measured for each predictor). Implicit coupling with
rollback stays stable.

**Energy test of the guard.** The gas, the piston, its spring, its damper and the constant
ambient pressure form a passive system. The coupling scheme's interface energy
``E_int = W_S - W_F`` (structure work minus fluid work, Piperno & Farhat 2001) is energy the
scheme created (or destroyed) that the physics did not. A stable scheme keeps it a small error,
growing like the energy exchanged times the scheme's order in H; an unstable one amplifies the
interface motion by a factor |lambda| > 1 every step, and ``|E_int|`` grows geometrically. The
guard stops the run when ``|E_int|`` exceeds ``coupling.guard.max_interface_energy`` of the energy
in play, the gas's initial energy ``E_0 = A sum_regions (p / (gamma - 1) + rho u^2 / 2)
(x_end - x_start)`` plus the gross work of the gas on the wall so far (:mod:`cosim.guard`). ``E_0``
comes from the scenario, so the test works with any FMU; how the default threshold separates the
stable runs of the stability sweeps from the unstable ones is in ``docs/explanation/coupling.md``.

**Measured stability limits.** :data:`STABILITY_LIMITS` is the one table of what each strategy
survives, in ``rho c A H / m``, measured on the light piston (``scenarios/hard/light_piston.yaml``,
200 steps, the fluid's ``ghost_pressure`` wall load, ``coupling.wall_motion: hermite``, the
builtin structure FMU, which outputs its acceleration) by ``studies/stability/sweep.py light``:
each explicit limit is the largest stable ratio after five bisections in log(ratio)
(``docs/measurements/hard.md``, "The explicit stability limit"); implicit coupling with IQN-ILS
and the first-order first guess converged at every ratio of the sweep and kept the closed system's
energy balance within its tolerance up to the entry's ``high``; above it the entry is still the
fallback, and the choice says the ratio lies beyond what was measured. The predictors use the
structure's acceleration; the limits were measured with an FMU that outputs it, so they do not
apply to one whose acceleration the master differentiates from the velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class AddedMass:
    """``rho c A H`` and, when the structure's mass is known, ``rho c A H / m``."""

    density: float  #: initial gas density next to the piston [kg/m3]
    sound_speed: float  #: initial sound speed there [m/s]
    area: float  #: piston area [m2]
    step: float  #: coupling step H [s]
    mass: float | None  #: structure mass [kg], None when the FMU's mass parameter is unknown

    @property
    def added_mass(self) -> float:
        """``rho c A H`` [kg]."""
        return self.density * self.sound_speed * self.area * self.step

    @property
    def ratio(self) -> float | None:
        """``rho c A H / m``, or None when the mass is unknown."""
        return self.added_mass / self.mass if self.mass else None

    def describe(self) -> str:
        gas = f"rho = {self.density:.4g} kg/m3, c = {self.sound_speed:.4g} m/s next to the piston"
        if self.ratio is None:
            return (
                f"rho c A H = {self.added_mass:.3g} kg ({gas}, A = {self.area:.4g} m2, H = {self.step:.3g} s); "
                "compare it with the structure's mass"
            )
        return (
            f"rho c A H / m = {self.ratio:.3g} ({gas}, A = {self.area:.4g} m2, H = {self.step:.3g} s, "
            f"m = {self.mass:.4g} kg)"
        )


@dataclass(frozen=True)
class StabilityLimit:
    """What one coupling strategy survives: stable for ``low <= rho c A H / m <= high``."""

    strategy: str  #: name in :data:`cosim.strategies.STRATEGIES`
    options: tuple  #: ``((key, value), ...)``: the strategy's options of the measured runs
    label: str  #: how the measurement tables name it
    high: float  #: the largest ratio measured stable
    low: float = 0.0  #: the smallest ratio the measurement covers with this verdict
    iterations_per_step: float = 1.0  #: mean sub-iterations per coupling step, the sweep's it/step (the cost)
    uses_acceleration: bool = False  #: its predictor reads the structure's acceleration
    limit_is_measured_edge: bool = True  #: False: ``high`` is the end of the sweep, not an instability


#: the measured limits (see the module docstring), cheapest first; an implicit entry's cost is the
#: most evaluations per step it needed on average at a ratio within its limit. IQN-ILS reusing two
#: steps is the cheaper up to its limit (it did not converge at ratio 30); IQN-ILS without reuse
#: converged at every ratio and is the fallback beyond every measured limit
STABILITY_LIMITS = (
    StabilityLimit(
        "serial_staggered", (("predictor", "second_order"),), "CSS, 2nd-order predictor", 1.86, uses_acceleration=True
    ),
    StabilityLimit(
        "serial_staggered", (("predictor", "first_order"),), "CSS, 1st-order predictor", 0.8, uses_acceleration=True
    ),
    StabilityLimit("serial_staggered", (("predictor", "none"),), "CSS, no predictor", 0.685),
    StabilityLimit(
        "parallel", (("predictor", "second_order"),), "parallel, 2nd-order predictor", 0.65, uses_acceleration=True
    ),
    StabilityLimit(
        "implicit",
        (("predictor", "first_order"), ("acceleration", (("name", "iqn-ils"), ("reuse", 2)))),
        "implicit, iqn-ils reuse 2",
        10.0,
        low=1e-3,
        iterations_per_step=5.6,
    ),
    StabilityLimit(
        "implicit",
        (("predictor", "first_order"), ("acceleration", (("name", "iqn-ils"),))),
        "implicit, iqn-ils",
        10.0,
        low=1e-3,
        iterations_per_step=5.9,
        limit_is_measured_edge=False,
    ),
)


def added_mass(scenario: Any, mass: float | None = None) -> AddedMass | None:
    # scenario: a cosim.scenario.Scenario (a layer above this module: typed by its use)
    """The added-mass figures of a resolved scenario (None for a rigid tube); ``mass``: the
    structure's, when known (:attr:`cosim.plan.RunPlan.structure_mass`)."""
    interface = scenario.interface
    if interface is None:
        return None
    fluid = scenario.fluid
    region = fluid.region_at(interface.end)
    sound = math.sqrt(fluid.gamma * region.p / region.rho)
    return AddedMass(region.rho, sound, interface.area, scenario.timing.H, mass)


def initial_gas_energy(scenario: Any) -> float:
    # scenario: a cosim.scenario.Scenario (a layer above this module: typed by its use)
    """``E_0 = A sum (p / (gamma - 1) + rho u^2 / 2) (x_end - x_start)`` [J] of the initial regions."""
    return scenario.interface.area * scenario.fluid.energy_per_area()


def likely_cause(figures: AddedMass | None, coupling: Any = None) -> str:
    # coupling: a cosim.scenario.CouplingSetup (a layer above this module: typed by its use)
    """The sentence a divergence message ends with: the added-mass ratio and what to do, leaving out
    the remedies the run's ``coupling`` (a :class:`cosim.scenario.CouplingSetup`) already uses (a
    predictor, implicit coupling)."""
    if figures is None:
        return ""
    options = coupling.options if coupling is not None else {}
    implicit = coupling is not None and coupling.strategy == "implicit"
    ratio = figures.ratio
    if ratio is not None and ratio < 0.05:
        remedies = []
        if options.get("predictor") != "second_order":
            remedies.append("a structural predictor (coupling.predictor: second_order)")
        remedies.append("a smaller coupling.step")
        if not implicit:
            remedies.append("coupling.strategy: implicit")
        listed = remedies[0] if len(remedies) == 1 else ", ".join(remedies[:-1]) + ", or " + remedies[-1]
        return (
            f" Added mass is an unlikely cause: {figures.describe()} is small; the coupling step is too "
            f"coarse for the motion: use {listed}."
        )
    if implicit:
        return (
            f" The added-mass ratio is {figures.describe()}; implicit coupling is stable at any ratio once "
            "it converges: check the iterations (/strategy/) or use a smaller coupling.step."
        )
    return (
        f" Likely cause: the added-mass instability of explicit staggering, {figures.describe()} "
        "(unstable when it is of order one). Use coupling.strategy: implicit (stable at "
        "any ratio), or a smaller coupling.step (the ratio is proportional to it)."
    )
