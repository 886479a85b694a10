"""The kernels a multi-threaded solver calls (``FluidConfig.threads > 1``): :class:`ParallelKernels`.

It stands where the serial solver has :mod:`fluid.compiled` (``Workspace.kernels``): the
kernels of :mod:`fluid.parallel_kernels` where there is a parallel form, bound to the chunks of
the solver's pair list, and every other kernel serial, unchanged.  Importing this module imports
numba (the parallel kernels are JIT-compiled; see :mod:`fluid.compiled`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numba

from . import compiled
from . import parallel_conservative as conservative
from . import parallel_kernels as threaded
from .arrays import BoolArray, FloatArray, IntArray
from .params import ConfigError

if TYPE_CHECKING:
    from .workspace import Workspace

#: chunks per thread: two colours of chunks, several each, to balance uneven chunks
CHUNKS_PER_THREAD = 8
#: no chunk narrower than this many particles (each must also be wider than the longest span)
MIN_CHUNK = 256


def chunk_count(n_real: int, threads: int, longest_span: int) -> int:
    """How many chunks of consecutive ranks the pair kernels use (1: serial)."""
    widest = max(MIN_CHUNK, longest_span + 1)
    return max(1, min(CHUNKS_PER_THREAD * threads, n_real // widest))


def thread_limit() -> int:
    """numba's ``NUMBA_NUM_THREADS``: the most threads a parallel kernel can use."""
    # numba.config sets its options from the environment at import: no static attribute
    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


class ParallelKernels:
    """Parallel forms of the default configuration's kernels with the serial signatures.

    Parameters
    ----------
    threads : int
        numba threads (>= 2, at most numba's ``NUMBA_NUM_THREADS``).
    ws : fluid.workspace.Workspace
        Its pair list (a :class:`fluid.verlet_list.VerletPairList` with ``threads`` set) holds
        the chunks.
    """

    def __init__(self, threads: int, ws: Workspace) -> None:
        most = thread_limit()
        if threads > most:
            raise ConfigError(
                f"threads = {threads!r}: allowed is an integer in [1, {most}] (numba's NUMBA_NUM_THREADS)"
            )
        self.threads = threads
        self._ws = ws

    def __getattr__(self, name: str) -> Any:
        return getattr(compiled, name)  # a kernel without a parallel form: the serial one

    def use_threads(self) -> None:
        """numba's thread count is per calling thread: set it before advancing."""
        numba.set_num_threads(self.threads)

    @property
    def _ranks(self) -> IntArray:
        return self._ws.pairs.chunk_ranks

    def summation_density(
        self,
        rho: FloatArray,
        m: FloatArray,
        h: FloatArray,
        ghost_src: IntArray,
        n_real: int,
        n_total: int,
        kernel_id: int,
        pair_h_id: int,
        pair_i: IntArray,
        pair_j: IntArray,
        pair_w: FloatArray,
        n_pairs: int,
    ) -> None:
        threaded.summation_density(
            rho,
            m,
            h,
            ghost_src,
            n_real,
            n_total,
            kernel_id,
            pair_h_id,
            pair_i,
            pair_j,
            pair_w,
            n_pairs,
            self._ranks,
            self._ws.pairs.chunk_pairs,
        )

    def pressure_and_artificial_viscosity(
        self,
        acc: FloatArray,
        dedt: FloatArray,
        signal: FloatArray,
        m: FloatArray,
        v: FloatArray,
        rho: FloatArray,
        c: FloatArray,
        h: FloatArray,
        p_over_rho2: FloatArray,
        own_share: float,
        n_real: int,
        pair_i: IntArray,
        pair_j: IntArray,
        pair_dx: FloatArray,
        pair_gw: FloatArray,
        n_pairs: int,
        pair_h_id: int,
        a: float,
        b: float,
        phi_factor: float,
        ghost_side: IntArray,
        wall_force: FloatArray,
        wall_power: FloatArray,
        pair_ea: FloatArray,
        pair_eb: FloatArray,
    ) -> None:
        threaded.pressure_and_artificial_viscosity(
            acc,
            dedt,
            signal,
            m,
            v,
            rho,
            c,
            h,
            p_over_rho2,
            own_share,
            n_real,
            pair_i,
            pair_j,
            pair_dx,
            pair_gw,
            n_pairs,
            pair_h_id,
            a,
            b,
            phi_factor,
            ghost_side,
            wall_force,
            wall_power,
            pair_ea,
            pair_eb,
            self._ranks,
            self._ws.pairs.chunk_pairs,
        )

    def equation_of_state(
        self,
        rho: FloatArray,
        e: FloatArray,
        gamma: float,
        ghost_src: IntArray,
        n_real: int,
        n_total: int,
        p: FloatArray,
        c: FloatArray,
        signal: FloatArray,
        p_over_rho2: FloatArray,
    ) -> None:
        threaded.equation_of_state(rho, e, gamma, ghost_src, n_real, n_total, p, c, signal, p_over_rho2, self._ranks)

    def rk_stage(
        self,
        alpha: float,
        beta_dt: float,
        n: int,
        x0: FloatArray,
        v0: FloatArray,
        e0: FloatArray,
        rho0: FloatArray,
        x: FloatArray,
        v: FloatArray,
        e: FloatArray,
        rho: FloatArray,
        acc: FloatArray,
        dedt: FloatArray,
        drho: FloatArray,
        integrate_rho: bool,
        save_start: bool,
        weight_dt: float,
        wall_force: FloatArray,
        wall_power: FloatArray,
        wall_impulse: FloatArray,
        wall_work: FloatArray,
        check: bool,
        check_energy: bool,
    ) -> int:
        return threaded.rk_stage(
            alpha,
            beta_dt,
            n,
            x0,
            v0,
            e0,
            rho0,
            x,
            v,
            e,
            rho,
            acc,
            dedt,
            drho,
            integrate_rho,
            save_start,
            weight_dt,
            wall_force,
            wall_power,
            wall_impulse,
            wall_work,
            check,
            check_energy,
            self._ranks,
        )

    def time_step(
        self,
        h: FloatArray,
        signal: FloatArray,
        force_signal: FloatArray,
        force_limited: bool,
        e: FloatArray,
        dedt: FloatArray,
        n_real: int,
        courant: float,
        force_factor: float,
        energy_factor: float,
    ) -> tuple[float, int, int]:
        return threaded.time_step(
            h, signal, force_signal, force_limited, e, dedt, n_real, courant, force_factor, energy_factor, self._ranks
        )

    def conserve_step_same_pairs(
        self,
        w_dt: FloatArray,
        v_start: FloatArray,
        v: FloatArray,
        keep_v: FloatArray,
        shift: FloatArray,
        counts: IntArray,
        rec_i: IntArray,
        rec_j: IntArray,
        rec_ea: FloatArray,
        rec_eb: FloatArray,
        live_i: IntArray,
        live_j: IntArray,
        live_ea: FloatArray,
        live_eb: FloatArray,
        n_real: int,
        keep_src: IntArray,
        keep_side: IntArray,
        keep_n_ghosts: IntArray,
        m: FloatArray,
        e: FloatArray,
        wall_work: FloatArray,
    ) -> tuple[bool, int]:
        """:func:`fluid.parallel_conservative.conserve_step_same_pairs` with the serial
        ``conserve_step``'s arguments; the pairs split by the chunks of the live pair list."""
        return conservative.conserve_step_same_pairs(
            w_dt,
            v_start,
            v,
            keep_v,
            shift,
            counts,
            rec_i,
            rec_j,
            rec_ea,
            rec_eb,
            live_i,
            live_j,
            live_ea,
            live_eb,
            n_real,
            keep_src,
            keep_side,
            keep_n_ghosts,
            m,
            e,
            wall_work,
            self._ranks,
            self._ws.pairs.chunk_pairs,
        )

    def first_non_positive(self, e: FloatArray, n_real: int) -> int:
        return conservative.first_non_positive(e, n_real, self._ranks)

    def conserve_stage_pairs(
        self,
        weight_dt: float,
        shift: FloatArray,
        n_pairs: int,
        pair_i: IntArray,
        pair_j: IntArray,
        pair_ea: FloatArray,
        pair_eb: FloatArray,
        n_real: int,
        ghost_src: IntArray,
        ghost_side: IntArray,
        m: FloatArray,
        e: FloatArray,
        wall_work: FloatArray,
        *,
        chunk_pairs: IntArray,
    ) -> None:
        conservative.conserve_stage_pairs(
            weight_dt,
            shift,
            n_pairs,
            pair_i,
            pair_j,
            pair_ea,
            pair_eb,
            n_real,
            ghost_src,
            ghost_side,
            m,
            e,
            wall_work,
            chunk_pairs,
        )

    def keep_stage(
        self,
        k: int,
        v: FloatArray,
        ghost_src: IntArray,
        ghost_side: IntArray,
        n_real: int,
        n_ghosts: int,
        keep_v: FloatArray,
        keep_src: IntArray,
        keep_side: IntArray,
        keep_n_ghosts: IntArray,
        copy_pairs: bool,
        n_pairs: int,
        pair_i: IntArray,
        pair_j: IntArray,
        pair_ea: FloatArray,
        pair_eb: FloatArray,
        keep_i: IntArray,
        keep_j: IntArray,
        keep_ea: FloatArray,
        keep_eb: FloatArray,
    ) -> None:
        conservative.keep_stage(
            k,
            v,
            ghost_src,
            ghost_side,
            n_real,
            n_ghosts,
            keep_v,
            keep_src,
            keep_side,
            keep_n_ghosts,
            copy_pairs,
            n_pairs,
            pair_i,
            pair_j,
            pair_ea,
            pair_eb,
            keep_i,
            keep_j,
            keep_ea,
            keep_eb,
            self._ranks,
        )

    def variable_smoothing_length(
        self, h: FloatArray, h0: FloatArray, rho0: FloatArray, rho: FloatArray, n_real: int, dim: int, min_ratio: float
    ) -> None:
        if dim == 1:
            threaded.variable_smoothing_length(h, h0, rho0, rho, min_ratio, self._ranks)
        else:
            compiled.variable_smoothing_length(h, h0, rho0, rho, n_real, dim, min_ratio)

    def make_mirror_ghosts(
        self,
        x: FloatArray,
        v: FloatArray,
        m: FloatArray,
        e: FloatArray,
        h: FloatArray,
        rho: FloatArray,
        n_real: int,
        wall_x: FloatArray,
        wall_v: FloatArray,
        wall_active: BoolArray,
        reach: float,
        ghost_src: IntArray,
        ghost_side: IntArray,
    ) -> int:
        return threaded.make_mirror_ghosts(
            x, v, m, e, h, rho, n_real, wall_x, wall_v, wall_active, reach, ghost_src, ghost_side, self._ranks
        )

    def largest(self, values: FloatArray, n: int) -> float:
        ranks = self._ranks
        if n != ranks[-1]:
            return float(compiled.largest(values, n))
        return float(threaded.largest(values, n, ranks))
