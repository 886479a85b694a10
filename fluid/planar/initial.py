"""Initial particles of the planar solver: the blocks' square lattices, or given arrays."""

from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np

from ..arrays import FloatArray
from ..params import ConfigError
from .config import GasBlock

#: arrays of an initial particle set (``h`` optional: h_factor times the spacing by default)
FIELDS = ("x", "y", "u", "v", "rho", "e", "m")


def lattice(blocks: Iterable[GasBlock], spacing: float, gamma: float) -> dict[str, FloatArray]:
    """Square lattices of spacing ``spacing`` at the cell centres of every block, mass
    rho spacing^2, e = p / ((gamma - 1) rho)."""
    parts: dict[str, list[FloatArray]] = {k: [] for k in FIELDS}
    for block in blocks:
        nx = int(round((block.x_end - block.x_start) / spacing))
        ny = int(round((block.y_end - block.y_start) / spacing))
        gx, gy = np.meshgrid(
            block.x_start + (np.arange(nx) + 0.5) * spacing,
            block.y_start + (np.arange(ny) + 0.5) * spacing,
            indexing="ij",
        )
        n = nx * ny
        parts["x"].append(gx.ravel())
        parts["y"].append(gy.ravel())
        parts["u"].append(np.full(n, block.u))
        parts["v"].append(np.full(n, block.v))
        parts["rho"].append(np.full(n, block.rho))
        parts["e"].append(np.full(n, block.p / ((gamma - 1.0) * block.rho)))
        parts["m"].append(np.full(n, block.rho * spacing * spacing))
    return {k: np.concatenate(v) for k, v in parts.items()}


def checked_particles(particles: Any, h_default: float) -> dict[str, FloatArray]:
    """Float copies of a given particle set (``FIELDS``, optional ``h``), or a ConfigError
    naming the array and what is allowed."""
    if not isinstance(particles, dict):
        raise ConfigError(
            f"particles = {type(particles).__name__}: allowed is a dict of arrays {list(FIELDS)} (and optionally 'h')"
        )
    unknown = sorted(set(particles) - set(FIELDS) - {"h"})
    if unknown:
        raise ConfigError(f"particles key {unknown[0]!r}: allowed are {list(FIELDS) + ['h']}")
    missing = [k for k in FIELDS if k not in particles]
    if missing:
        raise ConfigError(f"particles: missing {missing[0]!r}")
    out = {k: np.array(particles[k], dtype=float).ravel() for k in particles}
    n = out["x"].size
    for k, values in out.items():
        if values.size != n:
            raise ConfigError(f"particles[{k!r}] has {values.size} values: allowed is one per particle ({n})")
        if not np.all(np.isfinite(values)):
            raise ConfigError(f"particles[{k!r}] has a value that is not finite")
    for k in ("rho", "e", "m") + (("h",) if "h" in out else ()):
        if np.any(out[k] <= 0.0):
            raise ConfigError(
                f"particles[{k!r}] has a value <= 0 (particle {int(np.argmin(out[k]))}): allowed are values > 0"
            )
    if n < 2:
        raise ConfigError(f"particles: {n} particle(s): allowed are at least 2")
    out.setdefault("h", np.full(n, h_default))
    return out


def hexagonal_positions(
    x_start: float, x_end: float, y_start: float, y_end: float, spacing: float, origin: tuple[float, float] = (0.0, 0.0)
) -> tuple[FloatArray, FloatArray]:
    """Positions of a close-packed (hexagonal) lattice in [x_start, x_end) x [y_start, y_end)
    with the particles per unit area of the square lattice of ``spacing``: neighbours
    a = spacing (2/sqrt 3)^(1/2) apart along rows parallel to x, the rows (sqrt 3 / 2) a
    apart and every other one shifted by a/2, a particle at ``origin``.  Each particle's six
    nearest neighbours are equally far, so no direction of the plane is one of particle rows
    the others are not (a square lattice's axes and diagonals are)."""
    a = spacing * math.sqrt(2.0 / math.sqrt(3.0))
    row = 0.5 * math.sqrt(3.0) * a
    j = np.arange(math.ceil((y_start - origin[1]) / row), math.floor((y_end - origin[1]) / row) + 1)
    xs: list[FloatArray] = []
    ys: list[FloatArray] = []
    for k in j:
        shift = origin[0] + 0.5 * a * (k % 2)
        i = np.arange(math.ceil((x_start - shift) / a), math.floor((x_end - shift) / a) + 1)
        x = shift + i * a
        y = np.full(i.size, origin[1] + k * row)
        keep = (x >= x_start) & (x < x_end) & (y >= y_start) & (y < y_end)
        xs.append(x[keep])
        ys.append(y[keep])
    return np.concatenate(xs), np.concatenate(ys)
