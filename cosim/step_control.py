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

The controller adapts forward only: a step over its share (``r_n > 1``) is kept and counted,
and the next one is smaller. Rolling the step back (fmi2GetFMUstate / fmi2SetFMUstate) and
redoing it is not done.
"""
from __future__ import annotations

import math

from .spec import ABSENT, REQUIRED, Scalar, Section
from .time_grid import AdaptiveGrid

#: the factor of one step change is kept within [1 / MAX_GROWTH, MAX_GROWTH]
MAX_GROWTH = 5.0
K_I, K_P = 0.3, 0.4
#: columns of the per-step series ``/step_control``
COLUMNS = ("time", "step", "error_ratio")
UNITS = {"step": "s", "error_ratio": "1"}


def _check(section: dict, path: str, problems) -> None:
    if section["min_step"] > section["max_step"]:
        problems.add(f"{path}.min_step", f"{section['min_step']!r} is above max_step ({section['max_step']!r}); "
                                         "allowed: min_step <= max_step")


OPTIONS = Section({
    "tolerance": Scalar(float, REQUIRED, "largest coupling error of the piston's displacement (the estimate of "
                                     "cosim.coupling_error), relative to its largest |displacement| so far",
                        low=0.0, low_open=True),
    "absolute": Scalar(float, 0.0, "absolute floor of the displacement tolerance, added to the relative part",
                       low=0.0, unit="m"),
    "min_step": Scalar(float, 1.0e-7, "smallest coupling step", low=0.0, low_open=True, unit="s"),
    "max_step": Scalar(float, 1.0e-3, "largest coupling step", low=0.0, low_open=True, unit="s"),
    "safety": Scalar(float, 0.9, "safety factor of the next step", low=0.0, low_open=True, high=1.0),
}, default=ABSENT, doc="adaptive coupling step (cosim.step_control): coupling.step is the first step; a PI "
                     "controller keeps the estimated displacement error within the tolerance, adapting forward "
                     "only (a step over its share is kept, the next is smaller); absent: the step is fixed",
    post=_check)


class StepController:
    """The next coupling step from the step just taken and its local error amplitude."""

    def __init__(self, settings: dict, t_start: float, t_end: float):
        self.tolerance, self.absolute = settings["tolerance"], settings["absolute"]
        self.min_step, self.max_step = settings["min_step"], settings["max_step"]
        self.safety = settings["safety"]
        self.duration = t_end - t_start
        self.scale = 0.0  #: the largest |q - r| so far
        self._previous_ratio = None
        self.over_tolerance = 0  #: steps kept over their share of the tolerance
        self.steps = []

    def next_step(self, h: float, local_error: float, displacement: float) -> tuple[float, float]:
        """``(next step, error ratio of the step just taken)``."""
        self.scale = max(self.scale, abs(displacement))
        budget = (self.tolerance * self.scale + self.absolute) * h / self.duration
        if local_error <= 0.0:
            ratio, factor = 0.0, MAX_GROWTH
        elif budget <= 0.0:
            ratio, factor = math.inf, 1.0 / MAX_GROWTH
        else:
            ratio = local_error / budget
            factor = self.safety * ratio ** -K_I
            if self._previous_ratio:
                factor *= (self._previous_ratio / ratio) ** K_P
            factor = min(MAX_GROWTH, max(1.0 / MAX_GROWTH, factor))
        if ratio > 1.0:
            self.over_tolerance += 1
        self._previous_ratio = ratio if 0.0 < ratio < math.inf else None
        self.steps.append(h)
        return min(self.max_step, max(self.min_step, h * factor)), ratio

    def report(self) -> dict:
        steps = sorted(self.steps)
        return {"steps": len(steps), "min_step_s": steps[0] if steps else math.nan,
                "median_step_s": steps[len(steps) // 2] if steps else math.nan,
                "max_step_s": steps[-1] if steps else math.nan, "over_tolerance": self.over_tolerance,
                "rollback": False}


def summary_line(report: dict) -> str:
    return (f"  step control   {report['steps']} steps, H from {report['min_step_s']:.3g} s to "
            f"{report['max_step_s']:.3g} s (median {report['median_step_s']:.3g} s); {report['over_tolerance']} "
            "step(s) over their share of the tolerance kept: forward adaptation only, no rollback")


class AdaptiveRun:
    """A run's adaptive stepping: its grid made as it goes, the controller, ``/step_control``.

    ``estimate``: the run's :class:`cosim.coupling_error.RunEstimate` (active); ``system``: its
    coupled system, whose grid is replaced by an :class:`~cosim.time_grid.AdaptiveGrid`.
    """

    def __init__(self, settings: dict, system, estimate, writer, rest_position: float):
        grid = system.grid
        self.grid = system.grid = AdaptiveGrid(grid.t_start, grid.t_end, settings["min_step"], settings["max_step"])
        self.controller = StepController(settings, grid.t_start, grid.t_end)
        self.system, self.estimator, self.rest = system, estimate.estimator, rest_position
        self.series = writer.add_series("step_control", COLUMNS, units=UNITS)
        self.next = system.H

    @property
    def finished(self) -> bool:
        return self.grid.finished

    def begin_step(self, n: int) -> None:
        """Make tick ``n + 1`` and give the system its step."""
        system = self.system
        h = self.grid.advance(self.next)
        system.H_prev, system.H = (system.H if n else h), h

    def end_step(self, n: int) -> None:
        """After the estimate of step ``n``: the next step, and the row of this one."""
        system = self.system
        h = system.H
        self.next, ratio = self.controller.next_step(h, self.estimator.local_error, system.q_end - self.rest)
        self.series.append((self.grid.time(n + 1), h, ratio))

    def report(self) -> dict:
        return self.controller.report()
