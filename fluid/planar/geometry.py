"""Geometry of the planar solver's walls: their faces in contact with the gas and their corners."""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..arrays import FloatArray
from ..kernels import KERNELS
from .config import PlanarConfig, PlanarWall


def face_lengths(config: PlanarConfig, init: Mapping[str, FloatArray]) -> FloatArray:
    """Each wall's face in contact with the gas [m]: the period when the wall lies along a
    periodic direction, else the extent along the wall of the initial particles within a
    kernel support of it, plus one spacing (the particles sit half a spacing from the ends)."""
    reach = KERNELS[config.kernel].SUPPORT * config.h_factor * config.spacing
    lengths = []
    for wall in config.walls:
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
    """Index pairs of perpendicular walls (they get corner ghosts)."""
    return [
        (a, b)
        for a in range(len(walls))
        for b in range(a + 1, len(walls))
        if abs(walls[a].normal[0] * walls[b].normal[0] + walls[a].normal[1] * walls[b].normal[1]) < 1e-12
    ]
