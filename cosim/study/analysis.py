"""What a study's table says: observed orders of convergence and the accuracy-cost Pareto front.

- :func:`observed_order`: the least-squares slope of ``log e`` against ``log h`` — for
  ``e ~ C h^p`` it is ``p``; with only two points it is the classic ``log(e1/e2) / log(h1/h2)``.
- :func:`local_orders`: the same between successive resolutions, coarsest pair first (shows where
  a sequence enters its asymptotic range).
- :func:`pareto_front`: the runs no other run beats in both cost and error (non-dominated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fluid.arrays import BoolArray, FloatArray


@dataclass(frozen=True)
class OrderFit:
    """``log e = log_constant + order log h`` fitted over ``points`` resolutions."""

    order: float
    log_constant: float
    points: int

    def predict(self, h: npt.ArrayLike) -> FloatArray:
        return np.exp(self.log_constant) * np.asarray(h, dtype=float) ** self.order


def _usable(h: npt.ArrayLike, e: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    h, e = np.asarray(h, dtype=float), np.asarray(e, dtype=float)
    if h.shape != e.shape:
        raise ValueError(f"h has shape {h.shape} and e has shape {e.shape}: allowed: equal shapes")
    keep = np.isfinite(h) & np.isfinite(e) & (h > 0) & (e > 0)
    return h[keep], e[keep]


def observed_order(h: npt.ArrayLike, e: npt.ArrayLike) -> OrderFit:
    """Least-squares fit of ``e = C h^p`` on log-log axes, over the finite, positive points.

    Returns ``OrderFit(nan, nan, n)`` when fewer than two distinct resolutions remain.
    """
    h, e = _usable(h, e)
    if np.unique(h).size < 2:
        return OrderFit(math.nan, math.nan, int(h.size))
    slope, intercept = np.polyfit(np.log(h), np.log(e), 1)
    return OrderFit(float(slope), float(intercept), int(h.size))


def local_orders(h: npt.ArrayLike, e: npt.ArrayLike) -> list[float]:
    """``log(e_k / e_{k+1}) / log(h_k / h_{k+1})`` between successive resolutions, from the coarsest
    pair to the finest (the order in which a refinement reads)."""
    h, e = _usable(h, e)
    order = np.argsort(h)[::-1]
    h, e = h[order], e[order]
    return [float(math.log(e[k + 1] / e[k]) / math.log(h[k + 1] / h[k])) for k in range(h.size - 1) if h[k + 1] != h[k]]


def pareto_front(cost: npt.ArrayLike, error: npt.ArrayLike) -> BoolArray:
    """Boolean mask of the non-dominated points: no other point has cost <= and error <= with one
    of them strictly smaller. Points with a non-finite cost or error are never on the front."""
    cost, error = np.asarray(cost, dtype=float), np.asarray(error, dtype=float)
    if cost.shape != error.shape:
        raise ValueError(f"cost has shape {cost.shape} and error has shape {error.shape}: allowed: equal shapes")
    finite = np.isfinite(cost) & np.isfinite(error)
    front = finite.copy()
    for i in np.flatnonzero(finite):
        others = finite.copy()
        others[i] = False
        dominated = others & (cost <= cost[i]) & (error <= error[i]) & ((cost < cost[i]) | (error < error[i]))
        front[i] = not dominated.any()
    return front


#: a local order below this between the two finest points: the error has stopped falling with h
FLOOR_ORDER = 0.5
#: successive local orders within this of each other (largest minus smallest) agree
ORDER_SPREAD = 0.5


@dataclass(frozen=True)
class AsymptoticRange:
    """The finest points whose successive local orders agree, and the order fitted over them.

    ``h``/``e``: the points in the range, coarsest first (empty when there is none);
    ``floor_below``: the h below which the error stopped falling (None: it kept falling);
    ``why_none``: why there is no range ('' when there is one).
    """

    h: tuple[float, ...]
    e: tuple[float, ...]
    fit: OrderFit | None
    floor_below: float | None
    why_none: str


def asymptotic_range(h: npt.ArrayLike, e: npt.ArrayLike) -> AsymptoticRange:
    """Where a refinement ``(h, e)`` is in its asymptotic range.

    From the finest end, points are dropped while the finest pair's local order is below
    :data:`FLOOR_ORDER` (a floor: the reference's own error, or another error that does not depend
    on h); the range is then the longest run of finest points, at least three, whose successive
    local orders are positive and agree within :data:`ORDER_SPREAD`, and the order is the
    least-squares slope over it. Three points are the fewest that show two orders agreeing.
    """
    h, e = _usable(h, e)
    order = np.argsort(h)[::-1]
    h, e = h[order], e[order]
    if h.size < 3:
        return AsymptoticRange(
            (),
            (),
            None,
            None,
            f"{h.size} resolution(s) with a finite, positive error: three show whether the local orders agree",
        )
    local = local_orders(h, e)
    end, floor_below = h.size, None
    while end >= 2 and local[end - 2] < FLOOR_ORDER:
        end -= 1
        floor_below = float(h[end - 1])
    start = end - 1
    while start >= 1 and local[start - 1] > 0.0:
        window = local[start - 1 : end - 1]
        if max(window) - min(window) > ORDER_SPREAD:
            break
        start -= 1
    if end - start < 3:
        if end < 2:
            why = "the error does not fall with h at any resolution"
        else:
            shown = ", ".join(f"{p:.2f}" for p in local[: end - 1])
            why = f"local orders {shown} (coarsest first) disagree: not asymptotic"
        return AsymptoticRange((), (), None, floor_below, why)
    hs, es = h[start:end], e[start:end]
    return AsymptoticRange(tuple(map(float, hs)), tuple(map(float, es)), observed_order(hs, es), floor_below, "")
