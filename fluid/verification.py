"""Error measures against exact solutions, shared by the tests, the benchmarks and the README.

One definition of each measure, so that this solver and a peer's output are compared like for
like.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def l1_error(values: npt.ArrayLike, exact: npt.ArrayLike) -> float:
    """Particle-averaged L1 error, mean_i |q_i - q_exact(x_i)|.

    Averaging over particles (not over length) is what SPH codes usually report and needs no
    particle volumes, so it applies unchanged to any peer's particle output.
    """
    q, q_exact = np.asarray(values, dtype=float), np.asarray(exact, dtype=float)
    if q.shape != q_exact.shape or q.size == 0:
        raise ValueError(f"values shape {q.shape} and exact shape {q_exact.shape}: allowed are equal, non-empty shapes")
    return float(np.mean(np.abs(q - q_exact)))


def front_position(x: npt.ArrayLike, values: npt.ArrayLike, level: float, direction: str) -> float:
    """Where ``values`` first crosses ``level`` scanning in ``direction`` ("left_to_right" or
    "right_to_left"), linearly interpolated between particles: the position of a shock front
    taken at the mid-level between its two sides."""
    order = np.argsort(x)
    xs, qs = np.asarray(x, dtype=float)[order], np.asarray(values, dtype=float)[order]
    if direction == "right_to_left":
        xs, qs = xs[::-1], qs[::-1]
    elif direction != "left_to_right":
        raise ValueError(f"direction = {direction!r}: allowed are 'left_to_right', 'right_to_left'")
    above = qs >= level
    start = above[0]
    crossing = np.flatnonzero(above != start)
    if crossing.size == 0:
        raise ValueError(f"level = {level!r}: the values never cross it")
    k = crossing[0]
    x0, x1, f0, f1 = xs[k - 1], xs[k], qs[k - 1], qs[k]
    return float(x0 + (level - f0) * (x1 - x0) / (f1 - f0))


def plateau_value(x: npt.ArrayLike, values: npt.ArrayLike, x_from: float, x_to: float) -> float:
    """Median of ``values`` over the particles with x in [x_from, x_to] (a star-state plateau)."""
    xs, qs = np.asarray(x, dtype=float), np.asarray(values, dtype=float)
    inside = (xs >= min(x_from, x_to)) & (xs <= max(x_from, x_to))
    if not inside.any():
        raise ValueError(f"[x_from, x_to] = [{x_from!r}, {x_to!r}]: allowed is an interval containing particles")
    return float(np.median(qs[inside]))
