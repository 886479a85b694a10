"""The arrays the planar solver's compiled kernels share (:class:`PlanarWorkspace`)."""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..arrays import BoolArray, FloatArray, IntArray
from ..core_kernels import largest
from .pair_list import PlanarPairList

#: per-particle arrays (real particles first, then ghosts)
PARTICLE_ARRAYS = (
    "x",
    "y",
    "vx",
    "vy",
    "e",
    "rho",
    "h",
    "m",
    "p",
    "c",
    "signal",
    "ax",
    "ay",
    "dedt",
    "p_over_rho2",
    "conduction_rate",
)
#: the arrays that make up a particle's state (copied when the ghost capacity grows)
_STATE = ("x", "y", "vx", "vy", "e", "rho", "h", "m")


class PlanarWorkspace:
    """Arrays shared by the compiled kernels (conventions in :mod:`fluid.planar.kernels`).

    The solver sets the kernel's facts (``kernel_id``, ``support``, ``pair_h_id``) and the
    reference state of the smoothing length (``h0``, ``rho0``) after construction.
    """

    # per particle, real then ghosts: position, velocity, internal energy, density, smoothing
    # length, mass, pressure, sound speed, signal speed, rates, p/rho^2 and the conduction's rate
    x: FloatArray
    y: FloatArray
    vx: FloatArray
    vy: FloatArray
    e: FloatArray
    rho: FloatArray
    h: FloatArray
    m: FloatArray
    p: FloatArray
    c: FloatArray
    signal: FloatArray
    ax: FloatArray
    ay: FloatArray
    dedt: FloatArray
    p_over_rho2: FloatArray
    conduction_rate: FloatArray  # the heat conduction's weight of e_i in its own rate [1/s]
    ghost_src: IntArray  # per ghost: its real source particle
    ghost_wall: IntArray  # per ghost: the wall it is mirrored across
    ghost_wall2: IntArray  # per corner ghost: the second wall, else -1
    walls: FloatArray  # per wall: (px, py, nx, ny, vn)
    segments: FloatArray  # per wall: a finite wall's span, depth, previous face (fluid.planar.segments)
    corners: IntArray  # per corner of perpendicular walls: their two indices
    wall_active: BoolArray
    wall_force: FloatArray  # per wall: (fx, fy) and the power it gives the gas
    wall_power: FloatArray
    repulsion_force: FloatArray  # per wall: the part of wall_force that is its repulsion (27)
    repelled: BoolArray  # per wall: whether a repulsion (27) acts from it
    low: FloatArray  # per axis: a periodic direction's lower bound and period (0: not periodic)
    period: FloatArray
    pairs: PlanarPairList
    h0: FloatArray  # the real particles' initial smoothing length and density
    rho0: FloatArray
    kernel_id: int
    support: float
    pair_h_id: int

    def __init__(
        self,
        n_real: int,
        ghost_capacity: int,
        walls: Sequence[Sequence[float]],
        corners: Sequence[tuple[int, int]],
        low: Sequence[float],
        period: Sequence[float],
        chunks: int = 1,
        segments: Sequence[Sequence[float]] | None = None,
    ) -> None:
        self.n_real = n_real
        self.n_total = n_real
        self._allocate(ghost_capacity)
        n_walls = len(walls)
        self.walls = np.array(walls, dtype=float).reshape(n_walls, 5)
        whole = [(-np.inf, np.inf, np.inf, np.nan, np.nan)] * n_walls
        self.segments = np.array(whole if segments is None else segments, dtype=float).reshape(n_walls, 5)
        self.corners = np.array(corners, dtype=np.int64).reshape(len(corners), 2)
        self.wall_active = np.ones(n_walls, dtype=np.bool_)
        self.wall_force = np.zeros((n_walls, 2))
        self.wall_power = np.zeros(n_walls)
        self.repulsion_force = np.zeros((n_walls, 2))
        self.repelled = np.zeros(n_walls, dtype=np.bool_)
        self.low = np.asarray(low, dtype=float)
        self.period = np.asarray(period, dtype=float)
        self.pairs = PlanarPairList(n_real, 26 * n_real, chunks=chunks)  # ~23 pairs a particle at h = 1.3 dx

    def _allocate(self, ghost_capacity: int) -> None:
        size = self.n_real + ghost_capacity
        old = {k: getattr(self, k) for k in _STATE} if hasattr(self, "x") else {}
        for name in PARTICLE_ARRAYS:
            setattr(self, name, np.zeros(size))
        for name, values in old.items():
            getattr(self, name)[: self.n_real] = values[: self.n_real]
        for name in ("ghost_src", "ghost_wall", "ghost_wall2"):
            setattr(self, name, np.zeros(ghost_capacity, dtype=np.int64))

    def make_ghosts(self, kernel: Callable[..., int]) -> None:
        """Run a ghost-making kernel, growing the ghost capacity when it asks for more."""

        def run() -> int:
            return kernel(
                self.x,
                self.y,
                self.vx,
                self.vy,
                self.m,
                self.e,
                self.h,
                self.rho,
                self.n_real,
                self.walls,
                self.segments,
                self.period,
                self.corners,
                self.ghost_reach,
                self.ghost_src,
                self.ghost_wall,
                self.ghost_wall2,
            )

        n = run()
        if n < 0:
            self._allocate(int(1.5 * -n) + 16)
            n = run()
        self.n_total = self.n_real + n

    @property
    def ghost_reach(self) -> float:
        return self.support * largest(self.h, self.n_real)

    def nbytes(self) -> int:
        """Bytes held by the workspace's arrays (particles, ghosts, pairs, the threaded filter's
        scratch)."""
        arrays = [v for v in vars(self).values() if isinstance(v, np.ndarray)]
        arrays += [getattr(self.pairs, name) for name in self.pairs.ARRAYS]
        arrays += [self.pairs.cand_i, self.pairs.cand_j, self.pairs.x0, self.pairs.y0, self.pairs.h0]
        arrays += [*self.pairs.scratch, self.pairs.chunk_cands, self.pairs.chunk_pairs]
        return sum(a.nbytes for a in arrays)
