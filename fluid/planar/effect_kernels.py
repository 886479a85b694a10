"""Compiled kernels of the planar solver's optional effects (conventions in
:mod:`fluid.planar.kernels`)."""

from __future__ import annotations

import math

from numba import njit

from ..arrays import BoolArray, FloatArray, IntArray
from ..effect_kernels import APPROACH
from .segments import is_finite, nearest_image, nearest_point, tangent_coordinate


@njit(cache=True)
def _mirror(
    k: int,
    src: int,
    x: FloatArray,
    y: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    m: FloatArray,
    e: FloatArray,
    h: FloatArray,
    rho: FloatArray,
    walls: FloatArray,
    w: int,
    shift_x: float = 0.0,
    shift_y: float = 0.0,
) -> None:
    """Write the mirror image across wall ``w`` of particle ``src`` (at its periodic image
    shifted by (shift_x, shift_y)) into slot ``k``: position reflected, normal velocity
    reflected in the wall's frame (free slip)."""
    px, py, nx, ny, vn = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3], walls[w, 4]
    xs = x[src] + shift_x
    ys = y[src] + shift_y
    d = (xs - px) * nx + (ys - py) * ny
    x[k] = xs - 2.0 * d * nx
    y[k] = ys - 2.0 * d * ny
    un = vx[src] * nx + vy[src] * ny - vn
    vx[k] = vx[src] - 2.0 * un * nx
    vy[k] = vy[src] - 2.0 * un * ny
    m[k] = m[src]
    e[k] = e[src]
    h[k] = h[src]
    rho[k] = rho[src]


@njit(cache=True)
def make_mirror_ghosts(
    x: FloatArray,
    y: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    m: FloatArray,
    e: FloatArray,
    h: FloatArray,
    rho: FloatArray,
    n_real: int,
    walls: FloatArray,
    segments: FloatArray,
    period: FloatArray,
    corners: IntArray,
    reach: float,
    ghost_src: IntArray,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
) -> int:
    """Type-2 virtual particles: every real particle within ``reach`` of a wall is mirrored
    across it; near a corner of two perpendicular walls (``corners``: their index pairs) the
    mirror is mirrored again across the other wall, so a particle in the corner sees a complete
    support.  Across a finite wall (``segments``, :mod:`fluid.planar.segments`) the particles
    in front of its line within ``reach`` of it whose tangent coordinate lies within ``reach``
    of its span are mirrored (each periodic image of them, ``period``: per axis, 0 when not
    periodic): the particles a mirror seen through the segment can come from.  Returns the
    number of ghosts, or ``-(needed)`` when the arrays are too short."""
    capacity = ghost_src.shape[0]
    g = 0
    for w in range(walls.shape[0]):
        px, py, nx, ny = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
        finite = is_finite(segments, w)
        images_x = 1 if finite and period[0] > 0.0 else 0
        images_y = 1 if finite and period[1] > 0.0 else 0
        for i in range(n_real):
            for image_x in range(-images_x, images_x + 1):
                for image_y in range(-images_y, images_y + 1):
                    shift_x = image_x * period[0]
                    shift_y = image_y * period[1]
                    xs = x[i] + shift_x
                    ys = y[i] + shift_y
                    d = (xs - px) * nx + (ys - py) * ny
                    if d >= reach:
                        continue
                    if finite:
                        s = tangent_coordinate(xs, ys, walls, w)
                        if d <= 0.0 or s < segments[w, 0] - reach or s > segments[w, 1] + reach:
                            continue
                    if g < capacity:
                        _mirror(n_real + g, i, x, y, vx, vy, m, e, h, rho, walls, w, shift_x, shift_y)
                        ghost_src[g] = i
                        ghost_wall[g] = w
                        ghost_wall2[g] = -1
                    g += 1
    first = min(g, capacity)
    for q in range(corners.shape[0]):  # a source near both walls: its mirror across a, again
        a = corners[q, 0]
        b = corners[q, 1]
        for s in range(first):
            if ghost_wall[s] != a:
                continue
            k = n_real + s
            if (x[k] - walls[b, 0]) * walls[b, 2] + (y[k] - walls[b, 1]) * walls[b, 3] >= reach:
                continue
            if g < capacity:
                _mirror(n_real + g, k, x, y, vx, vy, m, e, h, rho, walls, b)
                ghost_src[g] = ghost_src[s]
                ghost_wall[g] = a
                ghost_wall2[g] = b
            g += 1
    if g > capacity:
        return -g
    return g


@njit(cache=True)
def _wall_gap(
    x: float, y: float, walls: FloatArray, segments: FloatArray, period: FloatArray, w: int
) -> tuple[float, float, float]:
    """``(r, nx, ny)``: the distance of (x, y) from the point of wall ``w`` that repels it and the
    direction from there (r = inf: none; on a whole line the foot of the normal, on a segment
    :func:`fluid.planar.segments.nearest_point` of the periodic image nearest to it)."""
    nx, ny = walls[w, 2], walls[w, 3]
    if not is_finite(segments, w):
        return (x - walls[w, 0]) * nx + (y - walls[w, 1]) * ny, nx, ny
    xi, yi = nearest_image(x, y, walls, segments, w, period)
    qx, qy, found = nearest_point(xi, yi, walls, segments, w)
    r = math.hypot(xi - qx, yi - qy)
    if not found or r <= 0.0:
        return math.inf, nx, ny
    return r, (xi - qx) / r, (yi - qy) / r


@njit(cache=True)
def wall_repulsion(
    ax: FloatArray,
    ay: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    x: FloatArray,
    y: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    h: FloatArray,
    n_real: int,
    walls: FloatArray,
    segments: FloatArray,
    period: FloatArray,
    active: BoolArray,
    r0: FloatArray,
    strength: float,
    n1: float,
    n2: float,
    wall_force: FloatArray,
    wall_power: FloatArray,
) -> None:
    """Repulsive force of the type-1 wall particle, eq. (27), per unit mass, for straight walls:
    a_i = D [(r0/r)^n1 - (r0/r)^n2] n / r for the distance r < r0 along the wall's normal n
    (x_iw / r^2 = n / r).  A finite wall repels from its nearest point (:func:`_wall_gap`: n is
    then the direction from that point, a start vertex repels radially).  The force is
    conservative (:func:`repulsion_energy`); the wall's power is the force times the wall's own
    velocity (what a wall moving along its normal gives the gas and the potential together, 0
    for a fixed wall).  Time-step limits as in :func:`fluid.effect_kernels.wall_repulsion`: the
    force criterion sqrt(h |a|) and the contact limit of a particle approaching within r0 + h,
    its gap to r0 credited."""
    for w in range(walls.shape[0]):
        if not active[w]:
            continue
        vn = walls[w, 4]
        r0w = r0[w]
        for i in range(n_real):
            r, nx, ny = _wall_gap(x[i], y[i], walls, segments, period, w)
            if r >= r0w + h[i] or r <= 0.0:
                continue
            approach = vn * (nx * walls[w, 2] + ny * walls[w, 3]) - (vx[i] * nx + vy[i] * ny)
            if approach > 0.0:  # it may close its gap to r0 and then APPROACH r0 of the spring
                sig = approach * h[i] / (max(r - r0w, 0.0) + APPROACH * r0w)
                if sig > signal[i]:
                    signal[i] = sig
            if r >= r0w:
                continue
            q = r0w / r
            acc = strength * (q**n1 - q**n2) / r
            ax[i] += acc * nx
            ay[i] += acc * ny
            wall_force[w, 0] += m[i] * acc * nx
            wall_force[w, 1] += m[i] * acc * ny
            wall_power[w] += m[i] * acc * vn * (nx * walls[w, 2] + ny * walls[w, 3])
            sig = math.sqrt(h[i] * abs(acc))
            if sig > signal[i]:
                signal[i] = sig


@njit(cache=True)
def repulsion_energy(
    m: FloatArray,
    x: FloatArray,
    y: FloatArray,
    n_real: int,
    walls: FloatArray,
    segments: FloatArray,
    period: FloatArray,
    active: BoolArray,
    r0: FloatArray,
    strength: float,
    n1: float,
    n2: float,
) -> float:
    """The potential of :func:`wall_repulsion`'s force, sum_i m_i D int_r^r0 [(r0/s)^n1 -
    (r0/s)^n2] / s ds = m_i D [((r0/r)^n1 - 1)/n1 - ((r0/r)^n2 - 1)/n2] (ln(r0/r) for n2 = 0)."""
    total = 0.0
    for w in range(walls.shape[0]):
        if not active[w]:
            continue
        r0w = r0[w]
        for i in range(n_real):
            r, _, _ = _wall_gap(x[i], y[i], walls, segments, period, w)
            if r >= r0w or r <= 0.0:
                continue
            q = r0w / r
            attract = (q**n2 - 1.0) / n2 if n2 > 0.0 else math.log(q)
            total += m[i] * strength * ((q**n1 - 1.0) / n1 - attract)
    return total


@njit(cache=True)
def body_force(
    ax: FloatArray, ay: FloatArray, signal: FloatArray, h: FloatArray, n_real: int, gx: float, gy: float
) -> None:
    """Constant acceleration (gx, gy) on every real particle, with the free-fall limit
    sqrt(h |g|) on the signal speed (Monaghan 1992)."""
    g = math.hypot(gx, gy)
    for i in range(n_real):
        ax[i] += gx
        ay[i] += gy
        sig = math.sqrt(h[i] * g)
        if sig > signal[i]:
            signal[i] = sig
