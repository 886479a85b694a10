"""What a study's errors are measured against: the exact Riemann solution, a finer run, or
Richardson extrapolation.

- :class:`ExactReference`: ``fluid.riemann`` (Toro ch. 4) for a two-region tube, valid while no
  wave has reached a tube end — :func:`exact_reference_for` refuses, with the reason, a scenario
  it does not hold for (more regions, gas moving at a wall, a piston not in equilibrium at the
  start, a snapshot after the first arrival). It gives fluid fields only: it knows nothing of the
  piston's history after the shock arrives.
- :class:`TabulatedReference`: a piston displacement history and fluid snapshots, from a
  reference run's results (:meth:`TabulatedReference.from_results`) or extrapolated
  (:func:`richardson`).

Richardson extrapolation (Richardson 1911; Roache 1998, ch. 5): with ``f_h = f + C h^p + ...``
and two resolutions ``h < r h``, ``f ~ f_h + (f_h - f_rh) / (r^p - 1)``. The order ``p`` is
assumed (``reference.richardson.order``) or estimated from three resolutions
(:func:`estimate_order`).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Protocol, Sequence

import numpy as np
import numpy.typing as npt

from fluid.arrays import FloatArray
from fluid.riemann import RiemannSolution

from ..errors import ScenarioError
from ..exact import riemann_reference
from ..scenario import Scenario

#: a run's results as :func:`cosim.results.read_results` reads them: dataset path -> array, and ``attrs``
ResultsData = Mapping[str, Any]
#: the fluid fields of one snapshot: the particles' x (increasing) and {rho, u, p} at them
Snapshot = tuple[FloatArray, dict[str, FloatArray]]


class Reference(Protocol):
    """What a study's errors are measured against (:class:`ExactReference`, :class:`TabulatedReference`)."""

    kind: str
    description: str

    def displacement(self, t: npt.ArrayLike) -> FloatArray | None:
        """The piston's displacement at the times ``t`` (NaN outside the reference's span), or None."""

    def fields(self, time: float, x: npt.ArrayLike) -> dict[str, FloatArray] | None:
        """The fluid fields at ``x`` at the snapshot ``time``, or None when the reference has none then."""


class ExactReference:
    """The exact Riemann solution of a two-region tube (fields only), valid before ``t_valid``."""

    kind = "exact"

    def __init__(self, solution: RiemannSolution, x0: float, t_valid: float) -> None:
        self.solution, self.x0, self.t_valid = solution, x0, t_valid
        self.description = (
            f"exact Riemann solution (fluid.riemann; membrane at x = {x0:g} m), valid until "
            f"the first wave reaches a tube end at t = {t_valid * 1e3:.4g} ms"
        )

    def displacement(self, t: npt.ArrayLike) -> None:
        return None

    def fields(self, time: float, x: npt.ArrayLike) -> dict[str, FloatArray] | None:
        if not time < self.t_valid:
            return None
        f = self.solution.sample(np.asarray(x, dtype=float), float(time), x0=self.x0)
        return {"rho": f.rho, "u": f.u, "p": f.p}


def exact_reference_for(scenario: Scenario, where: str = "the study") -> ExactReference:
    """The exact reference of a resolved :class:`~cosim.scenario.Scenario`, or :class:`ScenarioError`
    saying why it does not apply."""
    fluid = scenario.fluid
    regions = fluid.regions
    why = []
    if len(regions) != 2:
        raise _refuse(where, f"the tube has {len(regions)} gas region(s); the exact Riemann solution needs exactly 2")
    for end, region in (("left", regions[0]), ("right", regions[-1])):
        if region.u != 0.0:
            why.append(f"the gas at the {end} end moves (u = {region.u!r} m/s): the wall disturbs it at once")
    if scenario.interface is not None:
        region = fluid.region_at(scenario.interface.end)
        p_amb = scenario.interface.ambient_pressure
        if not math.isclose(region.p, p_amb, rel_tol=1e-12):
            why.append(
                f"the piston is not in equilibrium at the start (gas p = {region.p!r} Pa, ambient "
                f"{p_amb!r} Pa): it moves at once"
            )
        params = scenario.structure.parameters if scenario.structure is not None else {}
        for name in ("x0", "v0"):
            if params.get(name, 0.0) not in (0, 0.0):
                why.append(f"the structure starts with {name} = {params[name]!r}: the piston moves at once")
    if why:
        raise _refuse(where, "; ".join(why))
    reference = riemann_reference(regions, fluid.gamma, fluid.x_left, fluid.x_right)
    assert reference is not None, "a tube of two regions has an exact reference"
    times = scenario.output.snapshot_times
    if not times:
        raise _refuse(where, "it has no output.snapshot_times; the exact reference compares fluid snapshots")
    t_valid = reference.t_valid
    late = [t for t in times if not t < t_valid]
    if late:
        raise _refuse(
            where,
            f"its snapshot(s) at {', '.join(f'{t * 1e3:.4g} ms' for t in late)} come after the "
            f"first wave reaches the tube end x = {reference.x_first:g} m at t = {t_valid * 1e3:.4g} "
            f"ms; allowed: snapshots before {t_valid * 1e3:.4g} ms",
        )
    return ExactReference(reference.solution, reference.x0, t_valid)


def _refuse(where: str, reason: str) -> ScenarioError:
    return ScenarioError(
        [f"reference.exact: does not apply to {where}: {reason}; otherwise use a `run` or `richardson` reference"],
        "study",
    )


class TabulatedReference:
    """A displacement history ``q(t)`` and snapshots ``{time: (x, {rho, u, p})}`` (x increasing)."""

    kind = "tabulated"

    def __init__(
        self, t: npt.ArrayLike | None, q: npt.ArrayLike | None, snapshots: dict[float, Snapshot], description: str
    ) -> None:
        self.t = None if t is None else np.asarray(t, dtype=float)
        self.q = None if q is None else np.asarray(q, dtype=float)
        self.snapshots = snapshots
        self.description = description

    @classmethod
    def from_results(cls, data: ResultsData, description: str) -> TabulatedReference:
        """From :func:`cosim.results.read_results` of a reference run."""
        t = data.get("interface/time")
        q = data.get("interface/displacement") if is_coupled(data) else None
        return cls(t if q is not None else None, q, snapshots_of(data), description)

    def displacement(self, t: npt.ArrayLike) -> FloatArray | None:
        if self.q is None:
            return None
        assert self.t is not None, "a displacement history has its times"
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0] - 1e-15) & (t <= self.t[-1] + 1e-15)
        return np.where(inside, np.interp(t, self.t, self.q), np.nan)

    def fields(self, time: float, x: npt.ArrayLike) -> dict[str, FloatArray] | None:
        snap = _matching(self.snapshots, time)
        if snap is None:
            return None
        xs, values = snap
        return {k: np.interp(np.asarray(x, dtype=float), xs, v) for k, v in values.items()}


def is_coupled(data: ResultsData) -> bool:
    """Whether a results dict comes from a run with a structure (a piston history to compare)."""
    return data["attrs"].get("strategy", "fluid_only") != "fluid_only"


def snapshots_of(data: ResultsData) -> dict[float, Snapshot]:
    """``{time: (x sorted, {rho, u, p})}`` from a results dict (one entry per fluid snapshot)."""
    if "fluid/time" not in data:
        return {}
    out: dict[float, Snapshot] = {}
    for k, ts in enumerate(np.atleast_1d(data["fluid/time"])):
        x = np.asarray(data["fluid/x"][k], dtype=float)
        order = np.argsort(x, kind="stable")
        out[float(ts)] = (
            x[order],
            {f: np.asarray(data[f"fluid/{f}"][k], dtype=float)[order] for f in ("rho", "u", "p")},
        )
    return out


def _matching(snapshots: dict[float, Snapshot], time: float) -> Snapshot | None:
    for ts, snap in snapshots.items():
        if math.isclose(ts, time, rel_tol=1e-9, abs_tol=1e-15):
            return snap
    return None


def extrapolate(fine: npt.ArrayLike, coarse: npt.ArrayLike, ratio: float, order: float) -> FloatArray:
    """Richardson: ``fine + (fine - coarse) / (ratio^order - 1)``, ``ratio = h_coarse / h_fine > 1``."""
    if not ratio > 1.0:
        raise ValueError(f"ratio = {ratio!r}: allowed: h_coarse / h_fine > 1")
    if not order > 0.0:
        raise ValueError(f"order = {order!r}: allowed: > 0")
    fine, coarse = np.asarray(fine, dtype=float), np.asarray(coarse, dtype=float)
    return fine + (fine - coarse) / (ratio**order - 1.0)


def estimate_order(h: Sequence[float], differences: Sequence[float]) -> float:
    """The order ``p`` from three resolutions ``h1 < h2 < h3`` and the norms of the differences
    ``d21 = |f_h2 - f_h1|``, ``d32 = |f_h3 - f_h2|``: the root of
    ``(h3^p - h2^p) / (h2^p - h1^p) = d32 / d21`` (for a constant ratio r: ``p = log(d32/d21) / log r``).
    """
    h1, h2, h3 = (float(v) for v in h)
    d21, d32 = (float(v) for v in differences)
    if not (0.0 < h1 < h2 < h3):
        raise ValueError(f"h = {h!r}: allowed: three increasing resolutions > 0")
    if not (d21 > 0.0 and d32 > 0.0):
        raise ValueError(f"differences = {differences!r}: allowed: two norms > 0 (the runs differ)")
    target = d32 / d21

    def ratio(p: float) -> float:
        return (h3**p - h2**p) / (h2**p - h1**p)

    low, high = 1e-6, 30.0
    if not ratio(low) <= target <= ratio(high):
        raise ValueError(
            f"the differences {d21:.3e}, {d32:.3e} do not shrink like a power of h between "
            f"order {low:g} and {high:g}; the runs are not in the asymptotic range"
        )
    for _ in range(200):  # bisection: the ratio grows monotonically with p
        mid = 0.5 * (low + high)
        if ratio(mid) < target:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


#: estimated orders trusted for an extrapolation: below 0.5 the factor 1 / (r^p - 1) exceeds 2.4 for
#: r = 2 and amplifies noise more than it removes error; above 8 the sequence is no power law
ESTIMATED_ORDERS = (0.5, 8.0)


def richardson(
    runs: Sequence[tuple[float, ResultsData]], t_grid: FloatArray, order: float | None, description: str
) -> tuple[TabulatedReference, dict[str, float], list[str]]:
    """A :class:`TabulatedReference` extrapolated from runs of one group.

    ``runs`` = ``[(h, results dict), ...]`` sorted from the finest; the two finest are
    extrapolated, the third finest estimates the order when ``order`` is None. The displacement
    is compared on ``t_grid`` (max norm for the estimate), the fields on the finest run's
    particles (particle-mean L1 for the estimate). Each quantity is extrapolated on its own: one
    that does not converge like a power of h (a field the coupling step does not change, say), or
    whose estimated order is outside :data:`ESTIMATED_ORDERS`, is left out of the reference and
    named in ``skipped``. Returns ``(reference, orders, skipped)``.
    """
    needed = 2 if order is not None else 3
    if len(runs) < needed:
        raise ValueError(f"{len(runs)} completed run(s) in the group; Richardson needs {needed}")
    h = [r[0] for r in runs[:needed]]
    orders: dict[str, float] = {}
    skipped: list[str] = []

    def extrapolated(
        name: str, fine: FloatArray, coarse: FloatArray, coarser: FloatArray, norm: Callable[[FloatArray], float]
    ) -> FloatArray | None:
        try:
            p = order if order is not None else estimate_order(h, [norm(coarse - fine), norm(coarser - coarse)])
        except ValueError as exc:
            skipped.append(f"{name}: {exc}")
            return None
        if order is None and not ESTIMATED_ORDERS[0] <= p <= ESTIMATED_ORDERS[1]:
            skipped.append(
                f"{name}: its estimated order {p:.3g} is outside {ESTIMATED_ORDERS[0]:g} ... "
                f"{ESTIMATED_ORDERS[1]:g}: not a converging sequence"
            )
            return None
        orders[name] = p
        return extrapolate(fine, coarse, h[1] / h[0], p)

    series = [s for s in (_series(r[1], t_grid) for r in runs[:needed]) if s is not None]
    q_ref = None
    if len(series) == needed:  # every run has a displacement history
        q_ref = extrapolated("displacement", series[0], series[1], series[-1], lambda d: float(np.max(np.abs(d))))
    snaps = [snapshots_of(r[1]) for r in runs[:needed]]
    out: dict[float, Snapshot] = {}
    for ts, (x, fine) in snaps[0].items():
        others = [o for o in (_matching(s, ts) for s in snaps[1:]) if o is not None]
        if len(others) < needed - 1:  # a coarser run has no snapshot at ts
            continue
        on_fine = [{k: np.interp(x, o[0], o[1][k]) for k in fine} for o in others]
        values: dict[str, FloatArray] = {}
        for k in fine:
            value = extrapolated(
                f"{k}@{ts:g}", fine[k], on_fine[0][k], on_fine[-1][k], lambda d: float(np.mean(np.abs(d)))
            )
            if value is not None:
                values[k] = value
        if values:
            out[ts] = (x, values)
    return TabulatedReference(t_grid if q_ref is not None else None, q_ref, out, description), orders, skipped


def _series(data: ResultsData, t_grid: FloatArray) -> FloatArray | None:
    if "interface/displacement" not in data or not is_coupled(data):
        return None
    return np.interp(t_grid, data["interface/time"], data["interface/displacement"])
