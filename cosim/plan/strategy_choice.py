"""``coupling.strategy: auto``: the strategy chosen for the scene's added-mass ratio.

Explicit staggering is stable while ``rho c A H / m`` (:func:`cosim.stability.added_mass`: the gas
next to the piston at the start, the piston area, the coupling step, the structure's mass as the
scenario or the FMU states it) stays below a limit each strategy has measured
(:data:`cosim.stability.STABILITY_LIMITS`); implicit coupling with rollback is stable at every
measured ratio but costs several iterations per step. :func:`choose_strategy` takes the cheapest
candidate (fewest iterations per step, then the widest limit) whose limit, times the scenario's
``coupling.stability_margin``, the ratio respects, among those the FMUs can run: implicit coupling
needs state saving on both FMUs, a predictor the structure's acceleration output (the limits were
measured with one). With the mass unknown only the implicit strategy qualifies. With a wall that
does not move (``coupling.mode: one_way``) there is no added mass and the cheapest strategy the
FMUs run is taken. When nothing qualifies the run is refused before anything starts, with what is
allowed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

from ..errors import CapabilityError
from ..scenario import Scenario
from ..scenario.setup import frozen, thawed
from ..stability import STABILITY_LIMITS, AddedMass, StabilityLimit, added_mass
from ..strategies import STRATEGIES

if TYPE_CHECKING:  # build imports this module
    from .build import SidePlan


@dataclass(frozen=True)
class Candidate:
    """One row of the limits table, judged for this scene: ``why_not`` is empty when it qualifies."""

    limit: StabilityLimit
    why_not: str = ""


@dataclass(frozen=True)
class StrategyChoice:
    """The strategy ``auto`` chose, the figures it chose by, and the candidates it judged."""

    strategy: str
    options: dict[str, Any]
    label: str
    figures: AddedMass
    margin: float
    candidates: tuple[Candidate, ...]
    moves_wall: bool = True  #: False (coupling.mode one_way): the gas's wall stays put, no added mass

    @property
    def reason(self) -> str:
        """Why this strategy, in one sentence."""
        chosen = next(c.limit for c in self.candidates if not c.why_not and c.limit.label == self.label)
        ratio = self.figures.ratio
        if not self.moves_wall:
            return (
                f"the gas's wall does not move (coupling.mode one_way), so no added mass limits explicit "
                f"coupling: {chosen.label}, the cheapest strategy these FMUs run"
            )
        if ratio is None:
            return (
                f"{self.figures.describe()}: with the ratio unknown only implicit coupling, stable at every "
                "measured ratio, qualifies"
            )
        if chosen.strategy == "implicit":
            # a ratio equal to the limit in the digits shown is not beyond it
            beyond = (
                ""
                if float(f"{ratio:.3g}") <= chosen.high
                else f"; {ratio:.3g} is beyond the largest ratio measured stable ({chosen.high:g})"
            )
            return (
                f"{self.figures.describe()}: no explicit strategy qualifies with the stability margin "
                f"{self.margin:g}, so implicit coupling (measured stable from {chosen.low:g} to {chosen.high:g}, "
                f"at up to {chosen.iterations_per_step:g} iterations per step){beyond}"
            )
        return (
            f"{self.figures.describe()} <= {self.margin:g} x {chosen.high:g} (the stability margin times the "
            f"measured limit of {chosen.label}): the cheapest qualifying strategy, one iteration per step"
        )

    def text(self) -> str:
        """The choice, why, and why the cheaper candidates were passed over."""
        options = ", ".join(f"{k}: {v}" for k, v in self.options.items())
        lines = [f"{self.strategy} ({options}): {self.reason}"]
        for candidate in self.candidates:
            if candidate.limit.label == self.label:
                break
            lines.append(f"not {candidate.limit.label}: {candidate.why_not}")
        return "\n".join(lines)

    def data(self) -> dict[str, Any]:
        """Plain data for ``cosim plan --json``, the run summary and the results attributes."""
        return {
            "requested": "auto",
            "strategy": self.strategy,
            "options": thawed(self.options),
            "label": self.label,
            "added_mass_ratio": self.figures.ratio,
            "added_mass_kg": self.figures.added_mass,
            "stability_margin": self.margin,
            "reason": self.reason,
            "passed_over": {c.limit.label: c.why_not for c in self.candidates if c.why_not},
        }

    def applied_to(self, scenario: Scenario) -> Scenario:
        """``scenario`` with the chosen strategy and options in its coupling (its record still says auto)."""
        coupling = dataclasses.replace(scenario.coupling, strategy=self.strategy, options=frozen(self.options))
        return dataclasses.replace(scenario, coupling=coupling)


def _options(limit: StabilityLimit) -> dict[str, Any]:
    return {key: dict(value) if isinstance(value, tuple) else value for key, value in limit.options}


def _judge(
    limit: StabilityLimit,
    figures: AddedMass,
    margin: float,
    sides: Sequence[SidePlan],
    has_acceleration: bool,
    moves_wall: bool,
) -> str:
    """Why ``limit``'s strategy cannot run this scene ('' when it can); with a wall that does not
    move there is no added mass to limit it."""
    strategy = STRATEGIES[limit.strategy](**_options(limit))
    for side in sides:
        missing = strategy.requirements(side.label).missing(side.fmu.capabilities)
        if missing:
            flags = ", ".join(f'{side.fmu.flag_name(flag)}="false"' for flag in missing)
            return f"the {side.label} FMU '{side.fmu.name}' declares {flags}"
    if limit.uses_acceleration and not has_acceleration:
        return (
            "its predictor needs the structure's acceleration output (structure.variables.acceleration is "
            "null) and its limit was measured with one"
        )
    if not limit.limit_is_measured_edge or not moves_wall:
        return ""
    ratio = figures.ratio
    if ratio is None:
        return "the added-mass ratio is unknown (no structure mass)"
    if ratio > margin * limit.high:
        return f"rho c A H / m = {ratio:.3g} > {margin:g} x its measured limit {limit.high:g}"
    return ""


def choose_strategy(scenario: Scenario, mass: float | None, sides: Sequence[SidePlan]) -> StrategyChoice:
    """The strategy for ``coupling.strategy: auto`` (see the module docstring); ``sides``: the plan's
    :class:`~cosim.plan.SidePlan` of each FMU. Raises :class:`CapabilityError` when none qualifies."""
    figures = added_mass(scenario, mass)
    # auto is chosen for a scene with a structure, whose piston has an interface
    assert figures is not None and scenario.structure is not None, "auto chooses for a piston and a structure"
    margin = scenario.coupling.options["stability_margin"]
    has_acceleration = scenario.structure.has_acceleration
    ranked = sorted(STABILITY_LIMITS, key=lambda limit: (limit.iterations_per_step, -limit.high))
    moves_wall = scenario.coupling.mode.moves_wall
    candidates = tuple(
        Candidate(limit, _judge(limit, figures, margin, sides, has_acceleration, moves_wall)) for limit in ranked
    )
    chosen = next((c.limit for c in candidates if not c.why_not), None)
    if chosen is None:
        lines = [f"{c.limit.label}: {c.why_not}" for c in candidates]
        ok = [
            name
            for name, cls in STRATEGIES.items()
            if name != "fluid_only" and all(not cls().requirements(s.label).missing(s.fmu.capabilities) for s in sides)
        ]
        raise CapabilityError(
            f"coupling.strategy 'auto': no strategy is known to be stable for this scene ({figures.describe()}):\n  - "
            + "\n  - ".join(lines)
            + f"\nallowed: name a strategy these FMUs support ({', '.join(ok) or 'none'}), "
            "map the structure's mass (structure.parameter_names.mass), or use a smaller coupling.step "
            "(the ratio is proportional to it)"
        )
    return StrategyChoice(chosen.strategy, _options(chosen), chosen.label, figures, margin, candidates, moves_wall)
