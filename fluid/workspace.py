"""The arrays the compiled kernels share (:class:`Workspace`) and the facts of the initial
particle set that effects derive their parameters from (:class:`InitialSetup`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import compiled


@dataclass(frozen=True)
class InitialSetup:
    """Facts of the initial particle set that effects derive their parameters from."""

    wall_spacing: tuple  # initial particle spacing next to the left and right walls [m]
    sound_speed_max: float  # largest initial sound speed [m/s]


class Workspace:
    """Arrays shared by the compiled kernels: real particles first, ghosts after them.

    ``kernels`` is where the solver and its components take their compiled functions from:
    :mod:`fluid.compiled`, or a :class:`fluid.parallel.ParallelKernels` (then ``parallel`` is
    true).
    """

    def __init__(self, n_real: int, ghost_capacity: int):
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
        old = {k: getattr(self, k) for k in ("x", "v", "e", "rho", "h", "m")} \
            if hasattr(self, "x") else {}
        for name in ("x", "v", "e", "rho", "h", "m", "p", "c", "signal", "force_signal", "acc",
                     "dedt", "drho", "scratch", "p_over_rho2"):
            setattr(self, name, np.zeros(size))
        for name, values in old.items():
            getattr(self, name)[: self.n_real] = values[: self.n_real]
        self.ghost_src = np.zeros(ghost_capacity, dtype=np.int64)
        self.ghost_side = np.zeros(ghost_capacity, dtype=np.int64)

    def make_ghosts(self, kernel) -> None:
        """Run a ghost-making kernel, growing the ghost capacity when it asks for more."""
        args = lambda: (self.x, self.v, self.m, self.e, self.h, self.rho, self.n_real,  # noqa: E731
                        self.wall_x, self.wall_v, self.wall_active, self.ghost_reach,
                        self.ghost_src, self.ghost_side)
        n = kernel(*args())
        if n < 0:
            self._allocate(int(1.5 * -n) + 8)
            n = kernel(*args())
        self.n_total = self.n_real + n

    @property
    def ghost_reach(self) -> float:
        return self.support * self.kernels.largest(self.h, self.n_real)
