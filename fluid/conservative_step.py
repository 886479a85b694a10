"""Time discretisation of the energy equation that conserves the total energy exactly.

Why: an explicit Runge–Kutta step gives each stage's pair work to the internal energy with that
stage's velocities, while the kinetic energy changes by sum_i m_i vbar_i (v_i^(n+1) - v_i^n) with
vbar = (v^n + v^(n+1))/2.  The two differ by O(dt^3) per step, and in a strong shock that adds up
to more of the energy than a coupled run's energy balance can allow the fluid's integration
(scenarios/hard/strong_shock.yaml; docs/measurements/fluid.md, "Robustness").

What: every pair term of the momentum equation (21) (pressure, artificial viscosity (17)–(19),
viscous stress (15)) also writes, per pair p = (i, j), the coefficients of its energy rates,
de_i/dt += A_p (v_i - v_j) and de_j/dt += B_p (v_i - v_j) with m_i A_p + m_j B_p = m_i m_j
S_p dW_ij/dx_i, the work of the pair's force (:mod:`fluid.energy`).  :func:`keep_stage` keeps
them and the stage's velocities (the last stage's list is still the live one at the step's end);
after the last stage :func:`conserve_stage_pairs` replaces each
stage's v_i - v_j by vbar_i - vbar_j.  Summed over a step, a pair's internal energy change then
equals minus the kinetic energy its force gave, dt sum_k b_k m_i m_j S_p^k dW^k (vbar_i - vbar_j),
exactly.  A pair with a wall's mirror ghost, velocity 2 v_wall - v_source, takes vbar of its
source with the wall's stage velocity (prescribed), and the real particle's side of the exchange
goes to the wall's work (B_p = A_p + force/m_i for ghost pairs): the ghost pairs (i, mirror of k)
and (k, mirror of i) still add up to the wall force times the wall velocity, so a fixed wall does
no work, exactly as before.  The change is second order like the Runge–Kutta step
(vbar is the midpoint velocity): the energy of SSP-RK3 is then second order too.

Not made exact: the wall repulsion (27) and the body force act on single particles at stage
velocities (second-order error, as before); heat conduction conserves the internal energy by
itself.

Cost (``benchmarks/fluid/ab_cost.py``, Sod to t = 0.15): one copy of the first stage's pair list
per step and one compiled pass over both stages' pairs, about 15 % of the time of a step at 3204
particles; ``conservative_energy_step=False`` switches it off.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import compiled
from .arrays import FloatArray, IntArray
from .relocated import forward

#: a stage's pair list: i, j and the energy coefficients A_p, B_p
PairArrays = tuple[IntArray, IntArray, FloatArray, FloatArray]

if TYPE_CHECKING:
    from .workspace import Workspace


def __getattr__(name: str) -> Any:
    """The compiled passes live in :mod:`fluid.conservative_kernels`."""
    return forward(__name__, "conservative_kernels", name)


class StageRecord:
    """What the conservative step keeps of every stage of the current step but the last (whose
    pair list is still the live one when the step ends): the pair list with its coefficients,
    the velocities and the ghosts' sources and walls (ghosts are made anew every stage).

    Measured at 3204 particles: one copy per step instead of one per stage, and no alternating
    pair arrays (two sets of pair arrays made the neighbour search 30 % slower: cache).
    """

    def __init__(self, n_stages: int, n_real: int) -> None:
        self.n_stages = n_stages
        self.count = np.zeros(n_stages, dtype=np.int64)
        self.weight_dt = np.zeros(n_stages)
        self.v = np.zeros((n_stages, n_real))
        self.shift = np.zeros((n_stages, n_real))
        self.n_ghosts = np.zeros(n_stages, dtype=np.int64)
        self._ghost_rows(16)
        self._pair_rows(4 * n_real)
        self._live: PairArrays | None = None
        # each stage's pair chunks, with threads
        self.chunk_pairs: list[IntArray | None] = [None] * n_stages

    def _grown(self, name: str, shape: tuple[int, int], dtype: type[np.generic]) -> np.ndarray:
        new = np.zeros(shape, dtype=dtype)
        old = getattr(self, name, None)
        if old is not None:  # keep the stages of this step already recorded
            new[:, : old.shape[1]] = old
        return new

    def _ghost_rows(self, capacity: int) -> None:
        self.ghost_src = self._grown("ghost_src", (self.n_stages, capacity), np.int64)
        self.ghost_side = self._grown("ghost_side", (self.n_stages, capacity), np.int64)

    def _pair_rows(self, capacity: int) -> None:
        rows = (max(self.n_stages - 1, 1), capacity)
        self.i = self._grown("i", rows, np.int64)
        self.j = self._grown("j", rows, np.int64)
        self.ea = self._grown("ea", rows, np.float64)
        self.eb = self._grown("eb", rows, np.float64)

    def keep(self, k: int, ws: Workspace) -> None:
        pairs = ws.pairs
        self.count[k] = pairs.count
        n_ghosts = ws.n_total - ws.n_real
        if n_ghosts > self.ghost_src.shape[1]:
            self._ghost_rows(2 * n_ghosts)
        last = k == self.n_stages - 1
        if not last and pairs.count > self.i.shape[1]:
            self._pair_rows(int(1.25 * pairs.count) + 16)
        self._live = (pairs.i, pairs.j, pairs.ea, pairs.eb) if last else None
        if ws.parallel:
            self.chunk_pairs[k] = pairs.chunk_pairs.copy()
        ws.kernels.keep_stage(
            k,
            ws.v,
            ws.ghost_src,
            ws.ghost_side,
            ws.n_real,
            n_ghosts,
            self.v,
            self.ghost_src,
            self.ghost_side,
            self.n_ghosts,
            not last,
            pairs.count,
            pairs.i,
            pairs.j,
            pairs.ea,
            pairs.eb,
            self.i,
            self.j,
            self.ea,
            self.eb,
        )

    def _stage_pairs(self, k: int) -> PairArrays:
        if k == self.n_stages - 1:
            return self._recorded_live()
        return self.i[k], self.j[k], self.ea[k], self.eb[k]

    def _recorded_live(self) -> PairArrays:
        if self._live is None:
            raise RuntimeError("the conservative step needs the last stage kept (StageRecord.keep)")
        return self._live

    def conserve(
        self, weights: FloatArray, dt: float, v_start: FloatArray, ws: Workspace, wall_work: FloatArray
    ) -> int:
        """Apply the step's correction; the first particle left with e <= 0, else -1."""
        n = ws.n_real
        np.multiply(weights, dt, out=self.weight_dt)
        arguments = (
            self.weight_dt,
            v_start,
            ws.v,
            self.v,
            self.shift,
            self.count,
            self.i,
            self.j,
            self.ea,
            self.eb,
            *self._recorded_live(),
            n,
            self.ghost_src,
            self.ghost_side,
            self.n_ghosts,
            ws.m,
            ws.e,
            wall_work,
        )
        if not ws.parallel:
            return compiled.conserve_step(*arguments)
        kernels = ws.kernels
        done, bad = kernels.conserve_step_same_pairs(*arguments)  # the shifts; all if the pairs agree
        if done:
            return int(bad)
        for k in range(self.n_stages):
            i, j, ea, eb = self._stage_pairs(k)
            stage = (
                weights[k] * dt,
                self.shift[k],
                self.count[k],
                i,
                j,
                ea,
                eb,
                n,
                self.ghost_src[k],
                self.ghost_side[k],
                ws.m,
                ws.e,
                wall_work,
            )
            kernels.conserve_stage_pairs(*stage, chunk_pairs=self.chunk_pairs[k])
        return kernels.first_non_positive(ws.e, n)
