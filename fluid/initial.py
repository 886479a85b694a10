"""Initial particles from piecewise-constant gas regions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .arrays import FloatArray, IntArray
from .params import ConfigError

if TYPE_CHECKING:
    from .config import GasRegion


def apportion(n_total: int, shares: npt.ArrayLike) -> IntArray:
    """Split ``n_total`` into whole numbers proportional to ``shares`` (largest remainder), each >= 1."""
    weights = np.asarray(shares, dtype=float)
    ideal = n_total * weights / weights.sum()
    counts = np.maximum(np.floor(ideal).astype(np.int64), 1)
    while counts.sum() > n_total:
        # only possible after the >= 1 floor: take from the region furthest above its share
        counts[np.argmax(counts - ideal)] -= 1
    remainder = ideal - counts
    for k in np.argsort(-remainder, kind="stable")[: n_total - counts.sum()]:
        counts[k] += 1
    return counts


def place_particles(
    regions: Sequence[GasRegion], n_particles: int, spacing: str, gamma: float
) -> dict[str, FloatArray]:
    """Positions, masses, densities, velocities and specific energies of the real particles.

    Each region [x_start, x_end] of length L and density rho gets n_k particles at the centres
    of n_k equal cells, so the first particle sits half a spacing from a wall and the mirrored
    lattice continues it without a gap.  ``"equal_mass"`` chooses n_k proportional to the
    region's mass rho L (the paper's equal-mass particles, up to rounding n_k to whole numbers),
    ``"equal_spacing"`` proportional to L.
    """
    lengths = np.array([r.x_end - r.x_start for r in regions])
    masses = np.array([r.rho for r in regions]) * lengths
    counts = apportion(n_particles, masses if spacing == "equal_mass" else lengths)
    if np.any(counts < 1):
        raise ConfigError(f"n_particles = {n_particles!r}: allowed is enough particles for one per region")
    parts: dict[str, list[FloatArray]] = {"x": [], "m": [], "rho": [], "u": [], "e": [], "dx": []}
    for region, n in zip(regions, counts):
        dx = (region.x_end - region.x_start) / n
        parts["x"].append(region.x_start + (np.arange(n) + 0.5) * dx)
        parts["m"].append(np.full(n, region.rho * dx))
        parts["rho"].append(np.full(n, region.rho))
        parts["u"].append(np.full(n, region.u))
        parts["e"].append(np.full(n, region.p / ((gamma - 1.0) * region.rho)))
        parts["dx"].append(np.full(n, dx))
    return {k: np.concatenate(v) for k, v in parts.items()}
