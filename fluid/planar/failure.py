"""Readable reasons for a :class:`fluid.SimulationError` of the planar solver: which particle,
its state and the likely cause (the causes of :mod:`fluid.failure`, in the plane)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..failure import CLOSE
from .segments import inside_solid, is_finite, nearest_image, segment_distance
from .workspace import PlanarWorkspace


def particle_state(ws: PlanarWorkspace, i: int) -> str:
    return (
        f"particle {i} (x = {ws.x[i]:.6g} m, y = {ws.y[i]:.6g} m, rho = {ws.rho[i]:.4g} "
        f"kg/m3, u = {ws.vx[i]:.4g} m/s, v = {ws.vy[i]:.4g} m/s, p = {ws.p[i]:.4g} Pa, "
        f"e = {ws.e[i]:.4g} J/kg, h = {ws.h[i]:.4g} m)"
    )


def likely_causes(ws: PlanarWorkspace, i: int, wall_names: Sequence[str], by_energy: bool) -> list[str]:
    values = (ws.x[i], ws.y[i], ws.vx[i], ws.vy[i], ws.e[i], ws.rho[i], ws.h[i])
    if not all(math.isfinite(float(v)) for v in values):
        return [
            "its state is not finite (an earlier step overflowed: look for a wall driven "
            "into the gas without bound, e.g. an unstable coupling)"
        ]
    causes = []
    h = float(ws.h[i])
    if ws.e[i] <= 0.0 or by_energy:
        causes.append(
            "its internal energy is drained faster than the step can follow (e -> 0): "
            "it expands against a neighbour of much higher pressure"
        )
    n = ws.n_real
    gaps = np.hypot(ws.x[:n] - ws.x[i], ws.y[:n] - ws.y[i])
    gaps[i] = math.inf
    j = int(np.argmin(gaps))
    if gaps[j] < CLOSE * h:
        causes.append(
            f"it has collapsed onto particle {j} (distance {gaps[j]:.3g} m = "
            f"{gaps[j] / h:.2g} h): a compression the particle resolution cannot carry"
        )
    causes += wall_causes(ws, i, wall_names, h)
    if not causes:
        causes.append(
            f"its sound speed is {ws.c[i]:.4g} m/s over h = {h:.3g} m and its signal "
            f"speed {ws.signal[i]:.4g} m/s: the gas is heated or compressed far beyond "
            "its initial state"
        )
    return causes


def wall_causes(ws: PlanarWorkspace, i: int, wall_names: Sequence[str], h: float) -> list[str]:
    """The walls particle ``i`` is pressed against or behind; of the finite walls, the face of
    the solid it is nearest to (the one it came through)."""
    causes = []
    face, face_gap = "", math.inf
    x, y = float(ws.x[i]), float(ws.y[i])
    for w, name in enumerate(wall_names):
        if not is_finite(ws.segments, w):
            inside = -inside_solid(x, y, ws.walls, ws.segments, w)
            if inside < CLOSE * h:
                causes.append(
                    f"it is {'behind' if inside <= 0.0 else 'pressed against'} wall {name!r} (moving at "
                    f"{ws.walls[w, 4]:.4g} m/s along its normal; gap {inside:.3g} m): the wall is driven "
                    "into the gas faster than the gas can respond"
                )
            continue
        xi, yi = nearest_image(x, y, ws.walls, ws.segments, w, ws.period)
        depth = inside_solid(xi, yi, ws.walls, ws.segments, w)
        gap = -depth if depth >= 0.0 else segment_distance(xi, yi, ws.walls, ws.segments, w)
        if abs(gap) < abs(face_gap):
            face, face_gap = name, gap
    if face_gap < CLOSE * h:  # inside the solid, or close to its face
        causes.append(
            f"it is {'inside the solid behind' if face_gap <= 0.0 else 'pressed against'} the fixed wall "
            f"{face!r} (gap {face_gap:.3g} m): the gas's pressure there ({ws.p[i]:.4g} Pa) cannot hold it "
            "off; the repulsive force (27) (effect wall_repulsion) does"
        )
    return causes


def failure_message(
    ws: PlanarWorkspace, t: float, i: int, what: str, wall_names: Sequence[str], by_energy: bool = False
) -> str:
    if i < 0 or i >= ws.n_real:
        return f"{what} at t = {t!r} s"
    causes = "; ".join(likely_causes(ws, i, wall_names, by_energy))
    return f"{what} at t = {t!r} s: {particle_state(ws, i)}. Likely cause: {causes}"
