"""The divergence guard: which runs the master stops, and the message that says why.

Three kinds of test (thresholds under ``coupling.guard``; how they were chosen: ``docs/explanation/coupling.md``):

1. **bounds**, every step: a displacement, wall pressure or force that is not finite or exceeds
   its bound (``max_displacement`` from the structure's rest position, default the tube length;
   ``max_pressure``; ``max_force``);
2. **interface energy**, every step: ``|E_int| > max_interface_energy (E_0 + G)``, with ``E_int``
   the energy the coupling scheme created (Piperno & Farhat 2001, :mod:`cosim.coupled`), ``E_0``
   the gas's initial energy (:func:`cosim.stability.initial_gas_energy`) and ``G`` the gross work
   of the gas on the wall so far (``sum |dW_gas|``, everything that crossed the interface). A stable
   scheme's interface energy is an O(H^order) error *of the energy exchanged*, so it is measured
   against the energy in play, not against ``E_0`` alone: a first-order scheme on a run that
   exchanges more energy than the gas started with (the hard compression: ``G = 3.6 E_0``) is
   inaccurate in proportion, not unstable. An unstable scheme's ``E_int`` grows geometrically;
3. **energy balance**, every :data:`BALANCE_EVERY` steps (a slow signal: a saturated oscillation): ``|E(t) - E(0)| >
   max_energy_error (E_0 + G)`` with ``E`` the closed system's total energy (gas + piston + spring
   + damper - ambient work, :mod:`cosim.energy_balance`, the seed paper's eq. (28) as an energy
   identity). It catches the limit cycles of explicit staggering near its stability limit whose
   interface energy stays small while the wall, shaking inside each step, pumps energy the gas
   does not account for. Only when the fluid FMU reports its energies and the structure's are
   known (reported by its FMU or computed from its mass, stiffness and damping:
   :mod:`cosim.structure_energy`); the run's summary says when the test is off, and why.

The message names the test, the values and their allowance, the largest terms of the balance,
and the likely cause (:func:`cosim.stability.likely_cause`): the added-mass instability of
explicit staggering, or a coupling step too coarse for its scheme's order.

A run that passes every test can still end with an energy balance far off the energy the gas
exchanged with the piston: explicit staggering just above its stability limit settles into a
limit cycle that the energy in play, dominated by E_0, hides. :meth:`DivergenceGuard.final_warnings`
then warns when the balance error exceeds ``warn_energy_error`` of the gross work G
(``docs/explanation/coupling.md`` shows where the stability sweeps' runs fall against it).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, NoReturn

from . import energy_balance, stability
from .coupled import CoupledSystem, Side
from .errors import DivergenceError

#: how often (in steps) the energy balance is evaluated
BALANCE_EVERY = 64
_FLUID_ENERGIES = ("total_energy", "wall_work")
#: the structure's ``() -> (KE, PE, D)`` now (:meth:`cosim.structure_energy.StructureEnergy.meter`)
EnergyMeter = Callable[[], tuple[float, float, float]]


class DivergenceGuard:
    """The thresholds of one run, its per-step test (:meth:`step_test`) and its messages.

    ``scenario`` is the run's :class:`cosim.scenario.Scenario`; ``sides`` the master's FMU sides
    by label; ``mass`` the structure's mass when known (for the likely cause in the messages);
    ``structure_energy`` the function giving the structure's ``(KE, PE, D)`` now
    (:meth:`cosim.structure_energy.StructureEnergy.meter`), None when it is not available (the
    energy-balance test is then off).
    """

    def __init__(
        self,
        scenario: Any,  # a cosim.scenario.Scenario: a layer above this module
        sides: Mapping[str, Side],
        mass: float | None = None,
        structure_energy: EnergyMeter | None = None,
    ) -> None:
        guard = scenario.coupling.guard
        coupled = "structure" in sides
        self.scenario, self.mass = scenario, mass
        self.q_max = guard.max_displacement or math.inf
        # the piston's displacement from its rest position, in the structure's own units and axis
        # (an FMU may output an absolute position: structure.rest_position)
        self.q_rest = scenario.structure.rest_position if scenario.structure is not None else 0.0
        scale = abs(scenario.interface.wall_displacement.factor) if scenario.interface is not None else 1.0
        self.q_bound = self.q_max / scale
        # unset bounds are not compared every step; a non-finite value still shows in the works
        self.p_max = guard.max_pressure or math.inf
        self.f_max = guard.max_force or math.inf
        self.check_pressure_and_force = math.isfinite(self.p_max) or math.isfinite(self.f_max)
        energy_tests = coupled and scenario.coupling.mode.moves_wall  # one-way: E_int is the structure's work
        self.e_0 = stability.initial_gas_energy(scenario) if energy_tests else math.inf
        fraction = guard.max_interface_energy if energy_tests else None
        # f (E_0 + G) = e_base + f G; 1e300 instead of inf so that an infinite interface energy still trips
        self.e_fraction = fraction if fraction is not None else 0.0
        self.e_base = fraction * self.e_0 if fraction is not None else 1e300
        self.warn_fraction = guard.warn_energy_error if energy_tests else None
        self.balance_fraction = guard.max_energy_error if energy_tests else None
        self._balance = (
            _BalanceProbe(scenario.interface, sides, structure_energy) if self.balance_fraction is not None else None
        )
        if self._balance is not None and not self._balance.available:
            self._balance = None

    def step_test(self) -> Callable[[CoupledSystem], bool]:
        """The per-step test as one function of the coupled system, ``passes(system) -> bool``: the
        displacement within its bound, the interface energy within its allowance, and (when bounded)
        the wall pressure and the force within theirs. A NaN anywhere fails a comparison (the works
        carry p and F), so a non-finite state never passes. :meth:`diverged` says which test failed."""
        q_rest, q_max = self.q_rest, self.q_bound
        e_base, e_fraction, p_max, f_max = self.e_base, self.e_fraction, self.p_max, self.f_max
        if self.check_pressure_and_force:

            def passes(system: CoupledSystem) -> bool:
                return (
                    abs(system.q - q_rest) <= q_max
                    and abs(system.work_structure - system.work_fluid) <= e_base + e_fraction * system.gross_work
                    and abs(system.p) <= p_max
                    and abs(system.F) <= f_max
                )
        else:

            def passes(system: CoupledSystem) -> bool:
                return (
                    abs(system.q - q_rest) <= q_max
                    and abs(system.work_structure - system.work_fluid) <= e_base + e_fraction * system.gross_work
                )

        return passes

    def start(self, system: CoupledSystem) -> None:
        """The balance's reference state: the interface and the FMUs' outputs at the start."""
        if self._balance is not None:
            self._balance.start(system)

    # -- the tests --------------------------------------------------------------------------

    def check_block(self, system: CoupledSystem, n: int) -> None:
        """The energy-balance test at step ``n`` (called every :data:`BALANCE_EVERY` steps)."""
        if self._balance is None:
            return
        error = self._balance.error(system)
        allowed = self.balance_fraction * (self.e_0 + system.gross_work)
        if not abs(error) <= allowed:
            self._raise_balance(system, n, error, allowed)

    def diverged(self, system: CoupledSystem, n: int) -> NoReturn:
        """A per-step test failed at step ``n``: raise the :class:`DivergenceError` that says which."""
        t = system.time(n)
        cause = self._cause()
        checks = [
            ("displacement", system.q - self.q_rest, self.q_bound, "m"),
            ("wall pressure", system.p, self.p_max, "Pa"),
            ("force", system.F, self.f_max, "N"),
            ("interface energy", system.interface_energy, math.inf, "J"),
        ]
        for what, value, _, _ in checks:
            if not math.isfinite(value):
                raise DivergenceError(
                    f"diverged at t = {t:.9g} s (step {n}): the {what} is {value}; "
                    f"the coupled solution is no longer finite.{cause}"
                )
        # the energy test first: when it fails too, it names the cause (the coupling created the energy)
        e_int = system.interface_energy
        allowed = self.e_base + self.e_fraction * system.gross_work
        if not abs(e_int) <= allowed:
            in_play = self.e_0 + system.gross_work
            raise DivergenceError(
                f"coupling instability at t = {t:.9g} s (step {n}): the coupling scheme "
                f"{'created' if e_int > 0 else 'destroyed'} {abs(e_int):.4g} J = {abs(e_int) / in_play:.3g} of the "
                f"energy in play, E_0 + G = {in_play:.4g} J (the gas's initial energy E_0 = {self.e_0:.4g} J plus the "
                f"gross work G = {system.gross_work:.4g} J of the gas on the wall so far; allowed: "
                f"{self.e_fraction:g}, coupling.guard.max_interface_energy).{cause}"
            )
        for what, value, bound, unit in checks:
            if abs(value) > bound:
                raise DivergenceError(
                    f"diverged at t = {t:.9g} s (step {n}): |{what}| = {abs(value):.6g} {unit} "
                    f"exceeds the guard {bound:.6g} {unit} (coupling.guard); try a smaller "
                    f"coupling.step or another coupling.strategy.{cause}"
                )
        raise AssertionError("DivergenceGuard.diverged called on a step that passed every test")

    def final_warnings(self, balance: dict | None) -> list[str]:
        """The warnings of a finished run, from the master's final energy balance
        (:func:`cosim.energy_balance.summarise`): empty when it is within ``warn_energy_error``."""
        if self.warn_fraction is None or not balance or "not_available" in balance:
            return []
        relative = balance["relative_error"]
        if relative <= self.warn_fraction:  # NaN (no gross work) warns nothing: nothing was exchanged
            return []
        terms = balance["contributors_max_abs_J"]
        largest = max(terms, key=lambda name: abs(terms[name]))
        final = balance["contributors_J"]
        coupling_share = abs(final["interface_energy"]) + abs(final["ambient_mismatch"])
        sampling = ""
        if largest == "wall_pressure_mismatch" and coupling_share < 0.1 * balance["max_abs_error_J"]:
            # near vacuum: 4.13 of the 4.15 J mismatch is the first step, the coupling's share 2e-7 of G
            sampling = (
                f" The coupling's own share (interface energy and ambient mismatch) is {coupling_share:.3g} J: "
                "the wall pressure the master exchanges at the step ends misses how the gas's force varies "
                "inside the steps (an impulsive start, a wall shaking inside each step); a smaller "
                "coupling.step resolves more of it."
            )
        return [
            f"the energy balance is off by {balance['max_abs_error_J']:.4g} J = {relative:.3g} of the gross work "
            f"of the gas on the piston ({balance['scale_J']:.4g} J; allowed without this warning: "
            f"{self.warn_fraction:g}, coupling.guard.warn_energy_error): do not trust this result. The largest "
            f"term is {largest.replace('_', ' ')} ({terms[largest]:.3g} J).{sampling}{self._cause()}"
        ]

    # -- messages ---------------------------------------------------------------------------

    def _cause(self) -> str:
        return stability.likely_cause(stability.added_mass(self.scenario, self.mass), self.scenario.coupling)

    def _raise_balance(self, system, n, error, allowed):
        t = system.time(n)
        in_play = self.e_0 + system.gross_work
        terms = self._balance.terms(system)
        largest = sorted(terms.items(), key=lambda kv: -abs(kv[1]))
        listed = ", ".join(f"{name.replace('_', ' ')} {value:.3g} J" for name, value in largest)
        coupling_share = abs(terms["interface_energy"] + terms["ambient_mismatch"])
        if largest[0][0] == "wall_pressure_mismatch" and coupling_share < 0.1 * abs(error):
            why = (
                " The largest term is the wall-work mismatch: the wall, shaking inside each step, does work on the "
                "gas that the reported wall pressure does not account for. An explicit coupling near its "
                "stability limit does this (a saturated oscillation; its interface energy stays small)."
            )
        else:
            why = ""
        raise DivergenceError(
            f"energy balance broken at t = {t:.9g} s (step {n}): the closed system's energy changed by {error:.4g} J "
            f"= {abs(error) / in_play:.3g} of the energy in play, E_0 + G = {in_play:.4g} J (allowed: "
            f"{self.balance_fraction:g}, coupling.guard.max_energy_error); terms: {listed}.{why}{self._cause()}"
        )


class _BalanceProbe:
    """The closed system's energy from the FMU outputs the master already reads every step."""

    def __init__(
        self,
        interface: Any,  # a cosim.scenario.Interface: a layer above this module
        sides: Mapping[str, Side],
        structure_energy: EnergyMeter | None,
    ) -> None:
        fluid = sides.get("fluid")
        self.available = False
        if fluid is None or structure_energy is None:
            return
        names_f = fluid.output_names + fluid.diagnostic_names
        if not all(n in names_f for n in _FLUID_ENERGIES):
            return
        self.available = True
        self._fluid, self._structure_energy = fluid.outputs, structure_energy
        self._i_gas, self._i_wall = (names_f.index(n) for n in _FLUID_ENERGIES)
        self.area, self.ambient = interface.area, interface.ambient_force
        self._start = None

    def _state(self, system):
        gas = self.area * self._fluid[self._i_gas]
        wall = self.area * self._fluid[self._i_wall]
        structure = sum(self._structure_energy())
        return gas, wall, structure, system.q, system.q_fluid, system.work_fluid, system.work_structure

    def start(self, system: CoupledSystem) -> None:
        self._start = self._state(system)

    def terms(self, system: CoupledSystem) -> dict[str, float]:
        """Each term of :data:`cosim.energy_balance.CONTRIBUTORS` now [J] (their sum is the error)."""
        changes = (now - then for now, then in zip(self._state(system), self._start))
        return energy_balance.contributions(*changes, self.ambient)

    def error(self, system: CoupledSystem) -> float:
        return sum(self.terms(system).values())
