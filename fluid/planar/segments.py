"""Finite walls of the planar solver: wall segments, the faces of solids (compiled kernels).

A finite wall is the segment of its line with tangent coordinate s in [s0, s1] (t = (-n_y,
n_x), s = (x - point) . t), the face of the solid rectangle behind it, ``depth`` deep (the solid
only says where no particle may be).  A particle sees the plane along straight lines, and a
finite wall hides what lies behind it: by line of sight,

- a pair of real particles whose connecting line crosses a finite wall's segment (the two on
  opposite sides of its line) does not interact;
- the mirror ghosts of a finite wall are the mirrors of the real particles in front of its line
  (:func:`fluid.planar.effect_kernels.make_mirror_ghosts`), and a real particle interacts with
  one only when the line from it to the ghost crosses the segment: what it sees through the
  segment is the mirror image of the gas in front of it.

So every point of a particle's support is one particle: seen directly, or, when hidden behind a
segment, the mirror seen through the first segment the line crosses (a point behind a convex
solid is seen through the one face the line enters by, a point beyond it likewise): a lattice
at rest around an obstacle, convex corners included, sees complete supports.  And the rule is
symmetric: the line from i to the mirror of j and the line from j to the mirror of i are mirror
images and cross the wall's line at the same point, so with the pair (i, mirror of j) goes
(j, mirror of i), and a fixed segment exchanges no energy with the gas (the pairs' powers cancel
as across a whole wall).

The faces of a solid go round it counterclockwise (t is then the direction from a face's start
vertex, s0, to its end, s1).  A line through a vertex (within a round-off tolerance: a lattice
puts particles on the diagonals of a corner) crosses the face that starts there if it goes into
the solid, against the outward normal of the face that ends there too; else it passes the
corner and crosses neither.  Segment arrays: ``segments[w] = (s0, s1, depth, ex, ey)``, (ex,
ey) the normal of the face that ends at this face's start vertex (NaN: none, the vertex is a
free end), (-inf, inf, inf, nan, nan) for a whole line.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..arrays import FloatArray, Int32Array, IntArray

#: a crossing within this fraction of a segment's length of a vertex counts as through the vertex
VERTEX_TOLERANCE = 1e-9


@njit(cache=True)
def is_finite(segments: FloatArray, w: int) -> bool:
    return segments[w, 0] > -math.inf or segments[w, 1] < math.inf


@njit(cache=True)
def tangent_coordinate(x: float, y: float, walls: FloatArray, w: int) -> float:
    """s = (x - point) . t with t = (-n_y, n_x)."""
    return -(x - walls[w, 0]) * walls[w, 3] + (y - walls[w, 1]) * walls[w, 2]


@njit(cache=True)
def nearest_image(
    x: float, y: float, walls: FloatArray, segments: FloatArray, w: int, period: FloatArray
) -> tuple[float, float]:
    """The periodic image of (x, y) nearest to the middle of wall ``w``'s segment (``period``: per
    axis, 0 when not periodic)."""
    middle = 0.5 * (segments[w, 0] + segments[w, 1])
    mx = walls[w, 0] - middle * walls[w, 3]
    my = walls[w, 1] + middle * walls[w, 2]
    if period[0] > 0.0:
        x -= period[0] * math.floor((x - mx) / period[0] + 0.5)
    if period[1] > 0.0:
        y -= period[1] * math.floor((y - my) / period[1] + 0.5)
    return x, y


@njit(cache=True)
def segment_distance(x: float, y: float, walls: FloatArray, segments: FloatArray, w: int) -> float:
    """Distance of (x, y) from wall ``w``'s segment."""
    s = min(max(tangent_coordinate(x, y, walls, w), segments[w, 0]), segments[w, 1])
    return math.hypot(x - (walls[w, 0] - s * walls[w, 3]), y - (walls[w, 1] + s * walls[w, 2]))


@njit(cache=True)
def inside_solid(x: float, y: float, walls: FloatArray, segments: FloatArray, w: int) -> float:
    """How deep (x, y) lies inside the solid behind wall ``w`` (> 0 inside, else <= 0)."""
    d = (x - walls[w, 0]) * walls[w, 2] + (y - walls[w, 1]) * walls[w, 3]
    if not is_finite(segments, w):
        return -d
    s = tangent_coordinate(x, y, walls, w)
    if s < segments[w, 0] or s > segments[w, 1] or -d > segments[w, 2]:
        return -math.inf
    return -d


@njit(cache=True)
def crosses(xa: float, ya: float, xb: float, yb: float, walls: FloatArray, segments: FloatArray, w: int) -> bool:
    """Whether the line from (xa, ya), in front of wall ``w``'s line, to (xb, yb), behind it,
    crosses the wall's segment."""
    nx, ny = walls[w, 2], walls[w, 3]
    da = (xa - walls[w, 0]) * nx + (ya - walls[w, 1]) * ny
    db = (xb - walls[w, 0]) * nx + (yb - walls[w, 1]) * ny
    if da <= 0.0 or db >= 0.0:
        return False
    lam = da / (da - db)
    s = tangent_coordinate(xa + lam * (xb - xa), ya + lam * (yb - ya), walls, w)
    s0, s1 = segments[w, 0], segments[w, 1]
    tolerance = VERTEX_TOLERANCE * (s1 - s0)
    if s0 + tolerance < s < s1 - tolerance:
        return True
    if abs(s - s0) <= tolerance:  # through the start vertex: into the solid, or past its corner?
        return (xb - xa) * segments[w, 3] + (yb - ya) * segments[w, 4] < 0.0
    return False


@njit(cache=True)
def hidden(
    xa: float, ya: float, xb: float, yb: float, walls: FloatArray, segments: FloatArray, period: FloatArray
) -> bool:
    """Whether a finite wall's segment lies across the line between two real particles (taken
    at the periodic image of the pair nearest to each segment)."""
    for w in range(walls.shape[0]):
        if not is_finite(segments, w):
            continue
        mx, my = nearest_image(0.5 * (xa + xb), 0.5 * (ya + yb), walls, segments, w, period)
        sx = mx - 0.5 * (xa + xb)
        sy = my - 0.5 * (ya + yb)
        if crosses(xa + sx, ya + sy, xb + sx, yb + sy, walls, segments, w) or crosses(
            xb + sx, yb + sy, xa + sx, ya + sy, walls, segments, w
        ):
            return True
    return False


@njit(cache=True)
def drop_pairs_out_of_sight(
    x: FloatArray,
    y: FloatArray,
    n_real: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_w: FloatArray,
    pair_f: FloatArray,
    n_pairs: int,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    segments: FloatArray,
    period: FloatArray,
) -> int:
    """Remove, in place and in order, the pairs out of each other's sight (module docstring):
    real pairs with a finite wall across them, and ghosts of a finite wall not seen through its
    segment.  Returns the new number of pairs.  The particle i is taken at its periodic image
    next to j (x_j + dx).  A segment can only lie across a pair whose two particles are both
    closer to it than they are to each other: only such pairs are tested."""
    gap = np.full(n_real, math.inf)  # from the nearest segment
    for w in range(walls.shape[0]):
        if not is_finite(segments, w):
            continue
        for i in range(n_real):
            xi, yi = nearest_image(x[i], y[i], walls, segments, w, period)
            gap[i] = min(gap[i], segment_distance(xi, yi, walls, segments, w))
    kept = 0
    for k in range(n_pairs):
        j = pair_j[k]
        xi = x[j] + pair_dx[k]
        yi = y[j] + pair_dy[k]
        if j < n_real:
            r = math.sqrt(pair_dx[k] * pair_dx[k] + pair_dy[k] * pair_dy[k])
            keep = gap[j] > r or gap[pair_i[k]] > r or not hidden(xi, yi, x[j], y[j], walls, segments, period)
        else:
            g = j - n_real
            w = ghost_wall[g]
            keep = ghost_wall2[g] >= 0 or not is_finite(segments, w) or crosses(xi, yi, x[j], y[j], walls, segments, w)
        if keep:
            if kept != k:
                pair_i[kept] = pair_i[k]
                pair_j[kept] = j
                pair_dx[kept] = pair_dx[k]
                pair_dy[kept] = pair_dy[k]
                pair_w[kept] = pair_w[k]
                pair_f[kept] = pair_f[k]
            kept += 1
    return kept


@njit(cache=True)
def solid_intruder(
    x: FloatArray, y: FloatArray, n_real: int, walls: FloatArray, segments: FloatArray
) -> tuple[int, int]:
    """``(particle, wall)``: the first real particle inside the solid behind a finite wall and
    the face it is least deep behind (the one it came through), or (-1, -1)."""
    for i in range(n_real):
        face = -1
        least = math.inf
        for w in range(walls.shape[0]):
            if is_finite(segments, w):
                depth = inside_solid(x[i], y[i], walls, segments, w)
                if 0.0 <= depth < least:
                    face, least = w, depth
        if face >= 0:
            return i, face
    return -1, -1


@njit(cache=True)
def nearest_point(x: float, y: float, walls: FloatArray, segments: FloatArray, w: int) -> tuple[float, float, bool]:
    """The point of wall ``w`` that repels (x, y) by (27), and whether there is one: on a whole
    line, the foot of the normal; on a segment, the foot when it falls within [s0, s1), the start
    vertex s0 before it, none beyond s1 (the next face of the solid starts there) or behind the
    line."""
    px, py, nx, ny = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
    d = (x - px) * nx + (y - py) * ny
    if not is_finite(segments, w):
        return x - d * nx, y - d * ny, True
    s = tangent_coordinate(x, y, walls, w)
    if d <= 0.0 or s >= segments[w, 1]:
        return 0.0, 0.0, False
    s = max(s, segments[w, 0])
    return px - s * ny, py + s * nx, True


@njit(cache=True)
def inside_solids(x: FloatArray, y: FloatArray, walls: FloatArray, segments: FloatArray, w: int) -> FloatArray:
    """:func:`inside_solid` of every point (x, y) for wall ``w`` (-inf: not behind its segment)."""
    out = np.empty(x.size)
    for k in range(x.size):
        out[k] = inside_solid(x[k], y[k], walls, segments, w)
    return out
