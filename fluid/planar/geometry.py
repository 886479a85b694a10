"""Geometry of the planar solver's walls: their faces in contact with the gas, their corners, the
segments of finite walls and the faces of rectangular obstacles."""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ..arrays import FloatArray
from ..kernels import KERNELS
from ..params import ConfigError
from .config import PlanarConfig, PlanarWall


def face_lengths(config: PlanarConfig, init: Mapping[str, FloatArray]) -> FloatArray:
    """Each wall's face in contact with the gas [m]: a finite wall's segment; the period when a
    whole wall lies along a periodic direction, else the extent along the wall of the initial particles within a
    kernel support of it, plus one spacing (the particles sit half a spacing from the ends)."""
    reach = KERNELS[config.kernel].SUPPORT * config.h_factor * config.spacing
    lengths = []
    for wall in config.walls:
        if wall.span is not None:
            lengths.append(wall.span[1] - wall.span[0])
            continue
        tx, ty = -wall.normal[1], wall.normal[0]
        axis = "x" if abs(ty) < 1e-12 else "y" if abs(tx) < 1e-12 else None
        if axis is not None and axis in config.periodic:
            low, high = config.periodic[axis]
            lengths.append(high - low)
            continue
        near = wall.distance(init["x"], init["y"]) < reach
        along = init["x"][near] * tx + init["y"][near] * ty
        lengths.append(float(along.max() - along.min()) + config.spacing if near.any() else 0.0)
    return np.array(lengths)


def perpendicular_pairs(walls: Sequence[PlanarWall]) -> list[tuple[int, int]]:
    """Index pairs of perpendicular whole walls (they get corner ghosts; a finite wall's
    corners are convex, :mod:`fluid.planar.segments`)."""
    return [
        (a, b)
        for a in range(len(walls))
        for b in range(a + 1, len(walls))
        if walls[a].span is None
        and walls[b].span is None
        and abs(walls[a].normal[0] * walls[b].normal[0] + walls[a].normal[1] * walls[b].normal[1]) < 1e-12
    ]


def _vertex(wall: PlanarWall, end: int) -> tuple[float, float]:
    assert wall.span is not None
    (px, py), (nx, ny), s = wall.point, wall.normal, wall.span[end]
    return px - s * ny, py + s * nx


def segment_arrays(walls: Sequence[PlanarWall]) -> list[tuple[float, ...]]:
    """``(s0, s1, depth, ex, ey)`` per wall (the solver's ``segments``,
    :mod:`fluid.planar.segments`): (ex, ey) the normal of the finite wall that ends where this
    one starts (NaN: none); (-inf, inf, inf, nan, nan) for a whole line."""
    rows: list[tuple[float, ...]] = []
    finite = [w for w in walls if w.span is not None]
    for wall in walls:
        if wall.span is None or wall.depth is None:
            rows.append((-math.inf, math.inf, math.inf, math.nan, math.nan))
            continue
        start = _vertex(wall, 0)
        tolerance = 1e-9 * (wall.span[1] - wall.span[0])
        previous = [w for w in finite if w is not wall and math.dist(_vertex(w, 1), start) <= tolerance]
        normal = previous[0].normal if previous else (math.nan, math.nan)
        rows.append((*wall.span, wall.depth, *normal))
    return rows


#: the faces of a rectangular obstacle, counterclockwise: (suffix, start corner, outward normal)
_FACES = (
    ("bottom", (0, 0), (0.0, -1.0)),
    ("right", (1, 0), (1.0, 0.0)),
    ("top", (1, 1), (0.0, 1.0)),
    ("left", (0, 1), (-1.0, 0.0)),
)


def obstacle_walls(name: str, x_start: float, x_end: float, y_start: float, y_end: float) -> tuple[PlanarWall, ...]:
    """The four fixed faces ``<name>_bottom/right/top/left`` of the solid rectangle
    [x_start, x_end] x [y_start, y_end], the gas outside: finite walls going round it
    counterclockwise, each from its start vertex (span [0, its length]), each as deep as the
    rectangle.  Gas on two sides of an obstacle thinner than a kernel support interacts
    through it: make it thicker."""
    xs, ys = (x_start, x_end), (y_start, y_end)
    width, height = x_end - x_start, y_end - y_start
    if not (math.isfinite(width) and math.isfinite(height) and width > 0 and height > 0):
        raise ConfigError(
            f"obstacle {name!r} = [{x_start!r}, {x_end!r}] x [{y_start!r}, {y_end!r}]: allowed is "
            "x_start < x_end and y_start < y_end (finite)"
        )
    walls = []
    for suffix, (cx, cy), normal in _FACES:
        along, across = (width, height) if normal[0] == 0.0 else (height, width)
        walls.append(PlanarWall(f"{name}_{suffix}", (xs[cx], ys[cy]), normal, "fixed", span=(0.0, along), depth=across))
    return tuple(walls)
