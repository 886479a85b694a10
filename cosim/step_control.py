"""Adaptive coupling step: a PI controller on the run's coupling error.

``coupling.step_control`` sets a tolerance on one or both of two errors of the coupling:

- **displacement** (``tolerance``, ``absolute``): the piston's displacement error due to coupling,
  ``tol = tolerance * max |q - r| so far + absolute`` (``r`` the rest position). After every step
  the estimate (:mod:`cosim.coupling_error`) gives the displacement amplitude that step's defect
  adds to the run's error, ``l_n`` (the force's curvature taken on its trend,
  :mod:`cosim.force_trend`); the run stays within ``tol`` when every step spends at most its share
  of it, ``b_n = tol h_n / (t_end - t_0)``. A force change the step does not resolve (a shock
  reaching the piston inside the step) adds an impulse error no smaller step after it undoes: its
  mean displacement amplitude ``u_n`` may spend at most ``EVENT_SHARE * tol`` at once.
- **energy** (``energy_tolerance``, ``energy_absolute``): the interface energy (Piperno & Farhat
  2001; :mod:`cosim.coupled`) against ``energy_tolerance * W + energy_absolute``, ``W`` the work
  exchanged so far (the gross work of the gas on the piston, ``sum |F dq|``); no model of the
  structure is needed. ``E = W_S - W_F`` is the energy of the present mismatch of the structure and
  the fluid's wall, ``F (q - q_F)``, which the next steps exchange back, plus what the steps added
  for good, ``-int (q - q_F) dF`` (:func:`_settled_energy`): a step may add for good at most its
  share of the tolerance (that of the work it exchanged, at least the tolerance's per unit step),
  and the mismatch at its end may hold at most the tolerance. The
  per-step ``E_{n+1} - E_n`` itself would not do: whenever the step changes, the mismatch's change
  dominates it, and that falls no faster than the mismatch.

With the error ratio ``r_n`` (the largest of the criteria's: ``l_n / b_n``, ``u_n / (EVENT_SHARE
tol)``, the energy's) the next step is the PI controller's (Gustafsson 1991; Hairer & Wanner,
Solving ODEs II, IV.2)

    h_{n+1} = h_n * (safety / r_n)^(k_I) * (r_{n-1} / r_n)^(k_P),

its factor kept within ``[1/MAX_GROWTH, MAX_GROWTH]`` and the step within ``[min_step,
max_step]``: steady, the ratio is ``safety`` whatever the order of the error in ``h``. ``k_I =
0.3``, ``k_P = 0.4``: the gains for an error per unit step of first order in ``h`` (explicit
staggering without a predictor); for a second-order scheme they respond less than they could,
which is stable.

A step over its share (``r_n > 1``) is rejected when both FMUs can save their state
(fmi2GetFMUstate / fmi2SetFMUstate and the FMI 3.0 equivalents, through
:meth:`cosim.coupled.CoupledSystem.save`): it is redone from the state saved before it with the
step ``h safety / r_n`` (at least ``h / MAX_GROWTH``), until it is within its share or at
``min_step``. With FMUs that
cannot, the controller adapts forward only: the step is kept and counted, and the next one is
smaller; the summary says which.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol

from .coupled import CoupledSystem, RollbackToken
from .results import ResultsWriter
from .spec import ABSENT, Problems, Scalar, Section
from .time_grid import AdaptiveGrid

#: the factor of one step change is kept within [1 / MAX_GROWTH, MAX_GROWTH]
MAX_GROWTH = 5.0
K_I, K_P = 0.3, 0.4
#: the share of the displacement tolerance one step's unresolved force change may spend at once
EVENT_SHARE = 0.5
#: columns of the per-step series ``/step_control``
COLUMNS = ("time", "step", "error_ratio", "rejected")
UNITS = {"step": "s", "error_ratio": "1", "rejected": "1"}
#: criterion -> the keys that set it (the relative tolerance first)
CRITERIA = {"displacement": ("tolerance", "absolute"), "energy": ("energy_tolerance", "energy_absolute")}

#: a controller's state (:meth:`StepController.state`): the scale, the previous ratio, the steps
#: kept over their share, the number of steps recorded
ControllerState = tuple[float, float | None, int, int]


class StepEstimator(Protocol):
    """What the stepping reads of a run's coupling error estimator (:mod:`cosim.coupling_error`)."""

    local_error: float  #: the displacement amplitude the last step's defect adds [m]
    unresolved_error: float  #: that of its unresolved force change [m]

    def state(self) -> Any: ...  # the estimator's own state, handed back to set_state unchanged

    def set_state(self, state: Any) -> None: ...


class Estimate(Protocol):
    """A run's active coupling error estimate (:class:`cosim.coupling_error.RunEstimate`)."""

    @property
    def estimator(self) -> StepEstimator: ...


#: what a rejected step restores: the FMUs' saved state, the strategy's, the estimator's and the controller's
_SavedStep = tuple[RollbackToken, dict[str, Any], Any, ControllerState]


def criteria(settings: Mapping[str, Any]) -> list[str]:
    """The criteria a ``coupling.step_control`` section sets: those whose tolerance it gives."""
    return [name for name, (key, _) in CRITERIA.items() if settings.get(key) is not None]


def _check(section: dict[str, Any], path: str, problems: Problems) -> None:
    if section["min_step"] > section["max_step"]:
        problems.add(
            f"{path}.min_step",
            f"{section['min_step']!r} is above max_step ({section['max_step']!r}); allowed: min_step <= max_step",
        )
    if not criteria(section):
        problems.add(
            path,
            "sets no tolerance; allowed: tolerance (the displacement error), energy_tolerance (the "
            "interface energy), or both",
        )
    for name, (relative, absolute) in CRITERIA.items():
        if section.get(relative) is None and section.get(absolute):
            problems.add(
                f"{path}.{absolute}",
                f"{section[absolute]!r} is given without {relative}; allowed: {absolute} only with {relative} "
                f"(the {name} criterion)",
            )


def _tolerance(doc: str) -> Scalar:
    return Scalar(float, None, doc, low=0.0, low_open=True, nullable=True)


def _floor(what: str, unit: str) -> Scalar:
    return Scalar(float, 0.0, f"absolute floor of the {what} tolerance, added to the relative part", low=0.0, unit=unit)


OPTIONS = Section(
    {
        "tolerance": _tolerance(
            "displacement criterion: the largest coupling error of the piston's displacement (the estimate "
            "of cosim.coupling_error), relative to its largest |displacement| so far; null: no displacement "
            "criterion"
        ),
        "absolute": _floor("displacement", "m"),
        "energy_tolerance": _tolerance(
            "energy criterion: the largest interface energy the coupling creates or destroys (cosim.coupled), "
            "relative to the work the gas and the piston have exchanged so far; null: no energy criterion"
        ),
        "energy_absolute": _floor("energy", "J"),
        "min_step": Scalar(float, 1.0e-7, "smallest coupling step", low=0.0, low_open=True, unit="s"),
        "max_step": Scalar(float, 1.0e-3, "largest coupling step", low=0.0, low_open=True, unit="s"),
        "safety": Scalar(float, 0.9, "safety factor of the next step", low=0.0, low_open=True, high=1.0),
    },
    default=ABSENT,
    doc="adaptive coupling step (cosim.step_control): coupling.step is the first step; a PI "
    "controller keeps the estimated displacement error, the interface energy, or both within their "
    "tolerances (at least one given); a step over its share is redone from the FMUs' saved state "
    "when both can save it, else kept (forward only); absent: the step is fixed",
    post=_check,
)


@dataclass(frozen=True)
class StepErrors:
    """What one coupling step adds to the run's error, as the criteria read it."""

    local: float = 0.0  #: the displacement amplitude its defect adds [m] (cosim.coupling_error)
    unresolved: float = 0.0  #: that of the impulse error of its unresolved force change [m]
    displacement: float = 0.0  #: the piston's displacement from rest at its end [m]
    energy: float = 0.0  #: the interface energy it added for good (negative: took) [J] (:func:`_settled_energy`)
    exchanged: float = 0.0  #: the work exchanged so far, sum |F dq| [J]
    mismatch: float = 0.0  #: the energy of the wall mismatch at its end, F (q - q_F) [J]
    exchanged_in_step: float = 0.0  #: the work it exchanged, |F dq| over the step [J]


def _over(error: float, allowed: float) -> float:
    if error <= 0.0:
        return 0.0
    return error / allowed if allowed > 0.0 else math.inf


def describe(settings: Mapping[str, Any]) -> str:
    """The tolerances of a ``coupling.step_control`` section in words."""
    parts = []
    if settings.get("tolerance") is not None:
        parts.append(
            f"a displacement error of {settings['tolerance']:g} x max |displacement| + {settings['absolute']:g} m"
        )
    if settings.get("energy_tolerance") is not None:
        parts.append(
            f"an interface energy of {settings['energy_tolerance']:g} x the work exchanged + "
            f"{settings['energy_absolute']:g} J"
        )
    return " and ".join(parts)


class StepController:
    """The error ratio of a step and the step after it (:meth:`ratio`, then :meth:`accept` or
    :meth:`smaller`); its state is plain values (:meth:`state`), for a rolled-back step."""

    def __init__(self, settings: Mapping[str, Any], t_start: float, t_end: float) -> None:
        self.tolerance, self.absolute = settings["tolerance"], settings["absolute"]
        self.energy_tolerance, self.energy_absolute = settings["energy_tolerance"], settings["energy_absolute"]
        self.min_step, self.max_step = settings["min_step"], settings["max_step"]
        self.safety = settings["safety"]
        self.duration = t_end - t_start
        self.scale = 0.0  #: the largest |q - r| so far
        self._previous_ratio: float | None = None
        self.over_tolerance = 0  #: steps kept over their share of the tolerance
        self.steps: list[float] = []

    def ratio(self, h: float, errors: StepErrors) -> float:
        """The step's error over its share of the tolerance, the largest of the criteria's (0: none;
        inf: no tolerance yet)."""
        share = h / self.duration
        ratios = []
        if self.tolerance is not None:
            self.scale = max(self.scale, abs(errors.displacement))
            allowed = self.tolerance * self.scale + self.absolute
            ratios += [_over(errors.local, allowed * share), _over(errors.unresolved, allowed * EVENT_SHARE)]
        if self.energy_tolerance is not None:
            allowed = self.energy_tolerance * errors.exchanged + self.energy_absolute
            # the step's own share: of the work it exchanged, or of the work so far per unit step
            # (at a turning point a step exchanges none)
            step_share = max(self.energy_tolerance * errors.exchanged_in_step, allowed * share)
            ratios += [_over(abs(errors.energy), step_share), _over(abs(errors.mismatch), allowed)]
        return max(ratios)

    def accept(self, h: float, ratio: float, rejected: bool = False) -> float:
        """The step is kept: the next step (the PI controller; no larger than this one when this
        one was redone after a rejection, Hairer & Wanner IV.2)."""
        if ratio == 0.0:
            factor = MAX_GROWTH
        elif ratio == math.inf:
            factor = 1.0 / MAX_GROWTH
        else:
            factor = (self.safety / ratio) ** K_I
            if self._previous_ratio:
                factor *= (self._previous_ratio / ratio) ** K_P
        if ratio > 1.0:
            self.over_tolerance += 1
        self._previous_ratio = ratio if 0.0 < ratio < math.inf else None
        self.steps.append(h)
        return self._bounded(h * min(1.0 if rejected else MAX_GROWTH, max(1.0 / MAX_GROWTH, factor)))

    def smaller(self, h: float, ratio: float) -> float:
        """The step is rejected: the step to redo it with, ``h safety / ratio`` (within a factor
        ``1 / MAX_GROWTH``): within its share at once for an error of first order or higher in h."""
        factor = self.safety / ratio if ratio < math.inf else 0.0
        return self._bounded(h * max(1.0 / MAX_GROWTH, factor))

    def _bounded(self, h: float) -> float:
        return min(self.max_step, max(self.min_step, h))

    def state(self) -> ControllerState:
        return self.scale, self._previous_ratio, self.over_tolerance, len(self.steps)

    def set_state(self, state: ControllerState) -> None:
        self.scale, self._previous_ratio, self.over_tolerance, n = state
        del self.steps[n:]

    def report(self) -> dict[str, float]:
        steps = sorted(self.steps)
        return {
            "steps": len(steps),
            "min_step_s": steps[0] if steps else math.nan,
            "median_step_s": steps[len(steps) // 2] if steps else math.nan,
            "max_step_s": steps[-1] if steps else math.nan,
            "over_tolerance": self.over_tolerance,
        }


def summary_line(report: Mapping[str, Any]) -> str:
    if report["rollback"]:
        how = (
            f"{report['rejected']} step(s) rejected and redone from the FMUs' saved state; "
            f"{report['over_tolerance']} kept over their share at the smallest step"
        )
    else:
        how = (
            f"{report['over_tolerance']} step(s) over their share of the tolerance kept: forward adaptation "
            f"only, {report['why_forward_only']}"
        )
    return (
        f"  step control   {report['steps']} steps, H from {report['min_step_s']:.3g} s to "
        f"{report['max_step_s']:.3g} s (median {report['median_step_s']:.3g} s); {how}"
    )


class AdaptiveRun:
    """A run's adaptive stepping: its grid made as it goes, the controller, ``/step_control``.

    ``estimate``: the run's :class:`cosim.coupling_error.RunEstimate` (active; None without a
    displacement criterion and no estimate); ``system``: its coupled system, whose grid is
    replaced by an :class:`~cosim.time_grid.AdaptiveGrid`.
    ``why_forward_only``: why a step over its share cannot be rolled back ("" when it can: both
    FMUs save their state; the step is then redone, smaller, from the state saved before it,
    with the strategy's, the estimator's and the controller's own state as they were).
    """

    def __init__(
        self,
        settings: Mapping[str, Any],
        system: CoupledSystem,
        strategy: object,
        estimate: Estimate | None,
        writer: ResultsWriter,
        rest_position: float,
        why_forward_only: str,
    ) -> None:
        grid = system.grid
        self.grid = system.grid = AdaptiveGrid(grid.t_start, grid.t_end, settings["min_step"], settings["max_step"])
        self.controller = StepController(settings, grid.t_start, grid.t_end)
        self.system, self.strategy, self.rest = system, strategy, rest_position
        self.estimator: StepEstimator = estimate.estimator if estimate is not None else _NoEstimate()
        self.why_forward_only = why_forward_only
        self.series = writer.add_series("step_control", COLUMNS, units=UNITS)
        self.next = system.H
        self.rejected = 0
        self._ratio, self._rejected_here, self._energy, self._work = 0.0, 0, 0.0, 0.0
        self._saved: _SavedStep | None = None

    @property
    def finished(self) -> bool:
        return self.grid.finished

    @property
    def rollback(self) -> bool:
        return not self.why_forward_only

    def begin_step(self, n: int) -> None:
        """Make tick ``n + 1``, give the system its step, save what a rejection restores."""
        system = self.system
        h = self.grid.advance(self.next)
        system.H_prev, system.H = (system.H if n else h), h
        self._energy, self._work = _settled_energy(system, system.p, system.q), system.gross_work
        if self.rollback:
            self._saved = (
                system.save(),
                _strategy_state(self.strategy),
                self.estimator.state(),
                self.controller.state(),
            )

    def retry(self, n: int) -> bool:
        """After the estimate of step ``n``: True when the step is over its share of the tolerance
        and has been undone (FMUs, strategy, estimator, controller) with a smaller step to redo."""
        system = self.system
        h = system.H
        estimator = self.estimator
        errors = StepErrors(
            estimator.local_error,
            estimator.unresolved_error,
            system.q_end - self.rest,
            _settled_energy(system, system.p_end, system.q_end) - self._energy,
            system.gross_work,
            system.force(system.p_end) * (system.q_end - system.q_fluid),
            system.gross_work - self._work,
        )
        self._ratio = ratio = self.controller.ratio(h, errors)
        if not self.rollback or ratio <= 1.0:
            return False
        grid = self.grid
        start = grid.ticks[-2]
        if grid.target(start, self.controller.smaller(h, ratio)) - start >= h:
            return False  # at the smallest step, or the last one: it cannot shrink
        assert self._saved is not None, "begin_step saves the state whenever rollback is on"
        token, strategy_state, estimator_state, controller_state = self._saved
        system.restore(token)
        _set_strategy_state(self.strategy, strategy_state)
        self.estimator.set_state(estimator_state)
        self.controller.set_state(controller_state)
        self.rejected += 1
        self._rejected_here += 1
        grid.retract()
        system.H = grid.advance(self.controller.smaller(h, ratio))
        return True

    def end_step(self, n: int) -> None:
        """Step ``n`` is kept: free its saved state, choose the next step, record this one."""
        if self._saved is not None:
            self.system.free(self._saved[0])
            self._saved = None
        h = self.system.H
        self.next = self.controller.accept(h, self._ratio, self._rejected_here > 0)
        self.series.append((self.grid.time(n + 1), h, self._ratio, float(self._rejected_here)))
        self._rejected_here = 0

    def report(self) -> dict[str, Any]:
        return dict(
            self.controller.report(),
            work_exchanged_J=self.system.gross_work,
            rejected=self.rejected,
            rollback=self.rollback,
            why_forward_only=self.why_forward_only,
        )


def _settled_energy(system: CoupledSystem, p: float, q: float) -> float:
    """The interface energy less the energy of the present wall mismatch, ``F (q - q_F)``: the
    mismatch of the structure's displacement ``q`` and the fluid's wall ``q_F`` under the fluid's
    force ``F``, which the next steps exchange back (``E = W_S - W_F = F (q - q_F) - int (q - q_F)
    dF``). Its change over a step is what the step added for good, ``-dF`` times the mean mismatch
    (and a held force's error): the per-step interface energy itself is dominated, whenever the
    step changes, by the mismatch's change, which falls no faster than the mismatch."""
    return system.interface_energy - system.force(p) * (q - system.q_fluid)


def _strategy_state(strategy: object) -> dict[str, Any]:
    """A copy of a strategy's own state; its iteration log (the master's, emptied every step) stays."""
    return copy.deepcopy({key: value for key, value in vars(strategy).items() if key != "iteration_log"})


def _set_strategy_state(strategy: object, state: dict[str, Any]) -> None:
    vars(strategy).update(copy.deepcopy(state))
    log = getattr(strategy, "iteration_log", None)
    if log is not None:
        log.clear()  # the rejected attempt's evaluations


class _NoEstimate:
    """The estimator of a run controlled on the interface energy alone, without a displacement estimate."""

    local_error = unresolved_error = 0.0

    def state(self) -> None:
        return None

    def set_state(self, state: None) -> None:
        pass
