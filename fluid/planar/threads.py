"""Multi-threaded forms of the planar solver's costly kernels (numba ``parallel``).

Used when ``PlanarConfig.threads > 1`` (:class:`PlanarThreads` stands where the solver calls the
serial kernels).  Each runs the serial kernel's own loop (the ``*_in`` range functions and
:func:`fluid.planar.pair_filter.select_pairs`) over chunks, in parallel:

- pair loops: the candidates, and so the pairs filtered from them, come in bands of whole rows
  of cells of their owner (:func:`fluid.planar.search.candidate_pairs`), each band at least
  twice as high as the farthest an owner's pairs reach: a band's pairs write only into its own
  particles and its two neighbours', so the even bands run at the same time, then the odd
  ones, then the pairs with ghosts alone (they also add to the wall loads).  Near a band's
  edge the sums are added in another order than the serial loop's: equal to round-off;
- the filter: each band selects its pairs into scratch arrays, then copies them to their place
  in the running sum of the counts (the serial order) with their kernel values;
- the particle loops stay serial: a few per cent of a stage, less than a parallel region's
  start costs on a shared machine.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

import numba
import numpy as np
from numba import njit, prange

from ..arrays import FloatArray, Int32Array, IntArray
from ..params import ConfigError
from . import pair_kernels
from .pair_filter import pair_kernel_values, select_pairs
from .pair_kernels import density_in, pair_rates_in, reset_rates, self_density

if TYPE_CHECKING:
    from .pair_list import PlanarPairList

#: bands of the pair list per thread: several, to balance them
CHUNKS_PER_THREAD = 4


@njit(cache=True, parallel=True)
def filter_pairs(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    period: FloatArray,
    chunk_cands: IntArray,
    n_chunks: int,
    cand_i: Int32Array,
    cand_j: Int32Array,
    n_more: int,
    more_i: Int32Array,
    more_j: Int32Array,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_w: FloatArray,
    pair_f: FloatArray,
    chunk_pairs: IntArray,
    scratch_i: Int32Array,
    scratch_j: Int32Array,
    scratch_dx: FloatArray,
    scratch_dy: FloatArray,
    scratch_w: FloatArray,
    scratch_f: FloatArray,
) -> int:
    """:func:`fluid.planar.pair_filter.filter_pairs` by bands: each band selects its pairs into
    the scratch arrays from its first candidate's place (a band has no more pairs than
    candidates), then, from the running sum of the counts, copies them into the pair arrays
    with their kernel values.  The same pairs in the same order; ``chunk_pairs[c]`` becomes band
    c's first pair (``chunk_pairs[n_chunks]``: the first pair with a ghost)."""
    counts = np.empty(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        first, last = chunk_cands[c], chunk_cands[c + 1]
        counts[c] = select_pairs(x, y, h, support, pair_h_id, period, cand_i, cand_j, first, last, first, True,
                                 scratch_i, scratch_j, scratch_dx, scratch_dy, scratch_w, scratch_f)  # fmt: skip
    chunk_pairs[0] = 0
    for c in range(n_chunks):
        chunk_pairs[c + 1] = chunk_pairs[c] + counts[c]
    real = chunk_pairs[n_chunks]
    ghosts = select_pairs(x, y, h, support, pair_h_id, period, more_i, more_j, 0, n_more, real, False, pair_i,
                          pair_j, pair_dx, pair_dy, pair_w, pair_f)  # fmt: skip
    if real + ghosts > pair_i.shape[0]:
        return -(real + ghosts)
    for c in prange(n_chunks):
        source, target, count = chunk_cands[c], chunk_pairs[c], counts[c]
        pair_i[target : target + count] = scratch_i[source : source + count]
        pair_j[target : target + count] = scratch_j[source : source + count]
        pair_dx[target : target + count] = scratch_dx[source : source + count]
        pair_dy[target : target + count] = scratch_dy[source : source + count]
        pair_w[target : target + count] = scratch_w[source : source + count]
        pair_f[target : target + count] = scratch_f[source : source + count]
        pair_kernel_values(kernel_id, pair_w[target : target + count], pair_f[target : target + count])
    select_pairs(x, y, h, support, pair_h_id, period, more_i, more_j, 0, n_more, real, True, pair_i, pair_j, pair_dx,
                 pair_dy, pair_w, pair_f)  # fmt: skip
    pair_kernel_values(kernel_id, pair_w[real : real + ghosts], pair_f[real : real + ghosts])
    return real + ghosts


@njit(cache=True, parallel=True, error_model="numpy")
def summation_density(
    rho: FloatArray,
    m: FloatArray,
    h: FloatArray,
    ghost_src: IntArray,
    n_real: int,
    n_total: int,
    kernel_id: int,
    pair_h_id: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_w: FloatArray,
    n_pairs: int,
    chunk_pairs: IntArray,
    n_chunks: int,
) -> None:
    """:func:`fluid.planar.pair_kernels.summation_density`: the pairs by bands (two colours),
    then the ghost pairs."""
    self_density(rho, m, h, kernel_id, pair_h_id, 0, n_real)
    for colour in range(2):
        for q in prange((n_chunks - colour + 1) // 2):
            c = 2 * q + colour
            density_in(rho, m, n_real, pair_i, pair_j, pair_w, chunk_pairs[c], chunk_pairs[c + 1])
    density_in(rho, m, n_real, pair_i, pair_j, pair_w, chunk_pairs[n_chunks], n_pairs)
    for g in range(n_total - n_real):
        rho[n_real + g] = rho[ghost_src[g]]


@njit(cache=True, parallel=True, error_model="numpy")
def pair_rates(
    ax: FloatArray,
    ay: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    rho: FloatArray,
    c: FloatArray,
    h: FloatArray,
    e: FloatArray,
    p: FloatArray,
    p_over_rho2: FloatArray,
    own_share: float,
    n_real: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_f: FloatArray,
    n_pairs: int,
    pair_h_id: int,
    viscous: bool,
    a: float,
    b: float,
    phi_factor: float,
    conduct: bool,
    alpha: float,
    alpha_pressure: float,
    conduction_rate: FloatArray,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
    chunk_pairs: IntArray,
    n_chunks: int,
) -> None:
    """:func:`fluid.planar.pair_kernels.pair_rates` by bands (two colours), then the ghost pairs."""
    reset_rates(ax, ay, dedt, conduction_rate, conduct, 0, n_real)
    wall_force[:, :] = 0.0
    wall_power[:] = 0.0
    for colour in range(2):
        for q in prange((n_chunks - colour + 1) // 2):
            k = 2 * q + colour
            pair_rates_in(
                ax, ay, dedt, signal, m, vx, vy, rho, c, h, e, p, p_over_rho2, own_share, n_real, pair_i, pair_j,
                pair_dx, pair_dy, pair_f, pair_h_id, viscous, a, b, phi_factor, conduct, alpha, alpha_pressure,
                conduction_rate, ghost_wall, ghost_wall2, walls, wall_force, wall_power, chunk_pairs[k],
                chunk_pairs[k + 1],
            )  # fmt: skip
    pair_rates_in(
        ax, ay, dedt, signal, m, vx, vy, rho, c, h, e, p, p_over_rho2, own_share, n_real, pair_i, pair_j, pair_dx,
        pair_dy, pair_f, pair_h_id, viscous, a, b, phi_factor, conduct, alpha, alpha_pressure, conduction_rate,
        ghost_wall, ghost_wall2, walls, wall_force, wall_power, chunk_pairs[n_chunks], n_pairs,
    )  # fmt: skip


def thread_limit() -> int:
    """numba's ``NUMBA_NUM_THREADS``: the most threads a parallel kernel can use."""
    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


def checked_threads(threads: int) -> int:
    """``threads`` if numba can run that many, else a :class:`fluid.params.ConfigError`."""
    most = thread_limit()
    if threads > most:
        raise ConfigError(f"threads = {threads!r}: allowed is an integer in [1, {most}] (numba's NUMBA_NUM_THREADS)")
    return threads


class SerialKernels:
    """The pair loops of a stage that have a threaded form, serial (the default)."""

    summation_density = staticmethod(pair_kernels.summation_density)
    pair_rates = staticmethod(pair_kernels.pair_rates)

    def use_threads(self) -> None:
        """Nothing to set for a serial run."""


class ThreadedKernels(SerialKernels):
    """The same kernels with the serial signatures, the pair loops threaded by the bands of
    ``pairs``."""

    def __init__(self, threads: int, pairs: PlanarPairList) -> None:
        self.threads = checked_threads(threads)
        self._pairs = pairs

    def use_threads(self) -> None:
        """numba's thread count is per calling thread: set it before advancing."""
        numba.set_num_threads(self.threads)

    def summation_density(self, *args: Any) -> None:
        threaded: Callable[..., None] = summation_density
        threaded(*args, self._pairs.chunk_pairs, self._pairs.n_chunks)

    def pair_rates(self, *args: Any) -> None:
        threaded: Callable[..., None] = pair_rates
        threaded(*args, self._pairs.chunk_pairs, self._pairs.n_chunks)
