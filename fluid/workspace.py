"""The arrays the compiled kernels share (:class:`Workspace`) and the facts of the initial
particle set that effects derive their parameters from (:class:`InitialSetup`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import compiled
from .arrays import BoolArray, FloatArray, IntArray
from .verlet_list import VerletPairList

#: the per-particle float fields, real particles and ghosts alike (:meth:`Workspace._allocate`)
PARTICLE_FIELDS = (
    "x",
    "v",
    "e",
    "rho",
    "h",
    "m",
    "p",
    "c",
    "signal",
    "force_signal",
    "acc",
    "dedt",
    "drho",
    "scratch",
    "p_over_rho2",
)
#: the fields a growing ghost capacity keeps for the real particles (the rest are recomputed)
KEPT_FIELDS = ("x", "v", "e", "rho", "h", "m")


@dataclass(frozen=True)
class InitialSetup:
    """Facts of the initial particle set that effects derive their parameters from."""

    wall_spacing: tuple[float, float]  # initial particle spacing next to the left and right walls [m]
    sound_speed_max: float  # largest initial sound speed [m/s]


class Workspace:
    """Arrays shared by the compiled kernels: real particles first, ghosts after them.

    ``kernels`` is where the solver and its components take their compiled functions from:
    :mod:`fluid.compiled`, or a :class:`fluid.parallel.ParallelKernels` (then ``parallel`` is
    true).  The solver sets the kernel's facts (``kernel_id``, ``support``, ``pair_h_id``), the
    reference state of the smoothing length (``h0``, ``rho0``) and the pair list after
    construction.
    """

    # per particle, real then ghosts: position, velocity, internal energy, density, smoothing
    # length, mass, pressure, sound speed, signal speeds, rates and scratch
    x: FloatArray
    v: FloatArray
    e: FloatArray
    rho: FloatArray
    h: FloatArray
    m: FloatArray
    p: FloatArray
    c: FloatArray
    signal: FloatArray
    force_signal: FloatArray
    acc: FloatArray
    dedt: FloatArray
    drho: FloatArray
    scratch: FloatArray
    p_over_rho2: FloatArray
    ghost_src: IntArray  # per ghost: its real source particle
    ghost_side: IntArray  # per ghost: its wall, 0 left, 1 right
    wall_x: FloatArray  # per wall, left then right
    wall_v: FloatArray
    wall_active: BoolArray
    wall_force: FloatArray
    wall_power: FloatArray
    h0: FloatArray  # the real particles' initial smoothing length and density
    rho0: FloatArray
    kernel_id: int
    support: float
    pair_h_id: int
    pairs: VerletPairList
    # fluid.compiled, or a ParallelKernels standing in for it: the same kernels by name
    kernels: Any

    def __init__(self, n_real: int, ghost_capacity: int) -> None:
        self.kernels = compiled
        self.parallel = False
        self.n_real = n_real
        self.n_total = n_real
        self._allocate(ghost_capacity)
        self.wall_x = np.zeros(2)
        self.wall_v = np.zeros(2)
        self.wall_active = np.ones(2, dtype=np.bool_)
        self.wall_force = np.zeros(2)
        self.wall_power = np.zeros(2)

    def _allocate(self, ghost_capacity: int) -> None:
        size = self.n_real + ghost_capacity
        old = {k: getattr(self, k) for k in KEPT_FIELDS} if hasattr(self, "x") else {}
        for name in PARTICLE_FIELDS:
            setattr(self, name, np.zeros(size))
        for name, values in old.items():
            getattr(self, name)[: self.n_real] = values[: self.n_real]
        self.ghost_src = np.zeros(ghost_capacity, dtype=np.int64)
        self.ghost_side = np.zeros(ghost_capacity, dtype=np.int64)

    def make_ghosts(self, kernel: Callable[..., int]) -> None:
        """Run a ghost-making kernel, growing the ghost capacity when it asks for more."""

        def args() -> tuple:  # read again after a reallocation
            return (
                self.x,
                self.v,
                self.m,
                self.e,
                self.h,
                self.rho,
                self.n_real,
                self.wall_x,
                self.wall_v,
                self.wall_active,
                self.ghost_reach,
                self.ghost_src,
                self.ghost_side,
            )

        n = kernel(*args())
        if n < 0:
            self._allocate(int(1.5 * -n) + 8)
            n = kernel(*args())
        self.n_total = self.n_real + n

    @property
    def ghost_reach(self) -> float:
        return self.support * self.kernels.largest(self.h, self.n_real)
