"""Adaptive coupling step: a PI controller on the run's coupling error estimate.

``coupling.step_control`` sets a tolerance on the piston's displacement error due to coupling:
``tol = tolerance * max |q - r| so far + absolute`` (``r`` the rest position). After every step the
estimate (:mod:`cosim.coupling_error`) gives the displacement amplitude that step's defect adds to
the run's error, ``l_n``; the run stays within ``tol`` when every step spends at most its share of
it, ``b_n = tol h_n / (t_end - t_0)``. With the error ratio ``r_n = l_n / b_n`` the next step is the
PI controller's (Gustafsson 1991; Hairer & Wanner, Solving ODEs II, IV.2)

    h_{n+1} = h_n * safety * r_n^(-k_I) * (r_{n-1} / r_n)^(k_P),

its factor kept within ``[1/MAX_GROWTH, MAX_GROWTH]`` and the step within ``[min_step,
max_step]``. ``k_I = 0.3``, ``k_P = 0.4``: the gains for an error per unit step of first order in
``h`` (explicit staggering without a predictor); for a second-order scheme they respond less
than they could, which is stable.

A step over its share (``r_n > 1``) is rejected when both FMUs can save their state
(fmi2GetFMUstate / fmi2SetFMUstate and the FMI 3.0 equivalents, through
:meth:`cosim.coupled.CoupledSystem.save`): it is redone from the state saved before it with the
step ``h safety r_n^(-k_I)``, until it is within its share or at ``min_step``. With FMUs that
cannot, the controller adapts forward only: the step is kept and counted, and the next one is
smaller; the summary says which.
"""

from __future__ import annotations

import copy
import math

from .spec import ABSENT, REQUIRED, Scalar, Section
from .time_grid import AdaptiveGrid

#: the factor of one step change is kept within [1 / MAX_GROWTH, MAX_GROWTH]
MAX_GROWTH = 5.0
K_I, K_P = 0.3, 0.4
#: columns of the per-step series ``/step_control``
COLUMNS = ("time", "step", "error_ratio", "rejected")
UNITS = {"step": "s", "error_ratio": "1", "rejected": "1"}


def _check(section: dict, path: str, problems) -> None:
    if section["min_step"] > section["max_step"]:
        problems.add(
            f"{path}.min_step",
            f"{section['min_step']!r} is above max_step ({section['max_step']!r}); allowed: min_step <= max_step",
        )


OPTIONS = Section(
    {
        "tolerance": Scalar(
            float,
            REQUIRED,
            "largest coupling error of the piston's displacement (the estimate of "
            "cosim.coupling_error), relative to its largest |displacement| so far",
            low=0.0,
            low_open=True,
        ),
        "absolute": Scalar(
            float, 0.0, "absolute floor of the displacement tolerance, added to the relative part", low=0.0, unit="m"
        ),
        "min_step": Scalar(float, 1.0e-7, "smallest coupling step", low=0.0, low_open=True, unit="s"),
        "max_step": Scalar(float, 1.0e-3, "largest coupling step", low=0.0, low_open=True, unit="s"),
        "safety": Scalar(float, 0.9, "safety factor of the next step", low=0.0, low_open=True, high=1.0),
    },
    default=ABSENT,
    doc="adaptive coupling step (cosim.step_control): coupling.step is the first step; a PI "
    "controller keeps the estimated displacement error within the tolerance; a step over its "
    "share is redone from the FMUs' saved state when both can save it, else kept (forward "
    "only); absent: the step is fixed",
    post=_check,
)


class StepController:
    """The error ratio of a step and the step after it (:meth:`ratio`, then :meth:`accept` or
    :meth:`smaller`); its state is plain values (:meth:`state`), for a rolled-back step."""

    def __init__(self, settings: dict, t_start: float, t_end: float):
        self.tolerance, self.absolute = settings["tolerance"], settings["absolute"]
        self.min_step, self.max_step = settings["min_step"], settings["max_step"]
        self.safety = settings["safety"]
        self.duration = t_end - t_start
        self.scale = 0.0  #: the largest |q - r| so far
        self._previous_ratio = None
        self.over_tolerance = 0  #: steps kept over their share of the tolerance
        self.steps = []

    def ratio(self, h: float, local_error: float, displacement: float) -> float:
        """The step's local error over its share of the tolerance (0: none; inf: no tolerance yet)."""
        self.scale = max(self.scale, abs(displacement))
        budget = (self.tolerance * self.scale + self.absolute) * h / self.duration
        if local_error <= 0.0:
            return 0.0
        return local_error / budget if budget > 0.0 else math.inf

    def accept(self, h: float, ratio: float) -> float:
        """The step is kept: the next step (the PI controller)."""
        if ratio == 0.0:
            factor = MAX_GROWTH
        elif ratio == math.inf:
            factor = 1.0 / MAX_GROWTH
        else:
            factor = self.safety * ratio**-K_I
            if self._previous_ratio:
                factor *= (self._previous_ratio / ratio) ** K_P
        if ratio > 1.0:
            self.over_tolerance += 1
        self._previous_ratio = ratio if 0.0 < ratio < math.inf else None
        self.steps.append(h)
        return self._bounded(h * min(MAX_GROWTH, max(1.0 / MAX_GROWTH, factor)))

    def smaller(self, h: float, ratio: float) -> float:
        """The step is rejected: the step to redo it with (the integral part alone)."""
        factor = self.safety * ratio**-K_I if ratio < math.inf else 0.0
        return self._bounded(h * max(1.0 / MAX_GROWTH, factor))

    def _bounded(self, h: float) -> float:
        return min(self.max_step, max(self.min_step, h))

    def state(self) -> tuple:
        return self.scale, self._previous_ratio, self.over_tolerance, len(self.steps)

    def set_state(self, state: tuple) -> None:
        self.scale, self._previous_ratio, self.over_tolerance, n = state
        del self.steps[n:]

    def report(self) -> dict:
        steps = sorted(self.steps)
        return {
            "steps": len(steps),
            "min_step_s": steps[0] if steps else math.nan,
            "median_step_s": steps[len(steps) // 2] if steps else math.nan,
            "max_step_s": steps[-1] if steps else math.nan,
            "over_tolerance": self.over_tolerance,
        }


def summary_line(report: dict) -> str:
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

    ``estimate``: the run's :class:`cosim.coupling_error.RunEstimate` (active); ``system``: its
    coupled system, whose grid is replaced by an :class:`~cosim.time_grid.AdaptiveGrid`.
    ``why_forward_only``: why a step over its share cannot be rolled back ("" when it can: both
    FMUs save their state; the step is then redone, smaller, from the state saved before it,
    with the strategy's, the estimator's and the controller's own state as they were).
    """

    def __init__(self, settings: dict, system, strategy, estimate, writer, rest_position: float, why_forward_only: str):
        grid = system.grid
        self.grid = system.grid = AdaptiveGrid(grid.t_start, grid.t_end, settings["min_step"], settings["max_step"])
        self.controller = StepController(settings, grid.t_start, grid.t_end)
        self.system, self.strategy, self.estimator, self.rest = system, strategy, estimate.estimator, rest_position
        self.why_forward_only = why_forward_only
        self.series = writer.add_series("step_control", COLUMNS, units=UNITS)
        self.next = system.H
        self.rejected = 0
        self._ratio, self._rejected_here, self._saved = 0.0, 0, None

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
        self._ratio = ratio = self.controller.ratio(h, self.estimator.local_error, system.q_end - self.rest)
        if not self.rollback or ratio <= 1.0:
            return False
        grid = self.grid
        start = grid.ticks[-2]
        if grid.target(start, self.controller.smaller(h, ratio)) - start >= h:
            return False  # at the smallest step, or the last one: it cannot shrink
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
        self.next = self.controller.accept(h, self._ratio)
        self.series.append((self.grid.time(n + 1), h, self._ratio, float(self._rejected_here)))
        self._rejected_here = 0

    def report(self) -> dict:
        return dict(
            self.controller.report(),
            rejected=self.rejected,
            rollback=self.rollback,
            why_forward_only=self.why_forward_only,
        )


def _strategy_state(strategy) -> dict:
    """A copy of a strategy's own state; its iteration log (the master's, emptied every step) stays."""
    return copy.deepcopy({key: value for key, value in vars(strategy).items() if key != "iteration_log"})


def _set_strategy_state(strategy, state: dict) -> None:
    vars(strategy).update(copy.deepcopy(state))
    log = getattr(strategy, "iteration_log", None)
    if log is not None:
        log.clear()  # the rejected attempt's evaluations
