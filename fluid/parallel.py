"""The kernels a multi-threaded solver calls (``FluidConfig.threads > 1``): :class:`ParallelKernels`.

It stands where the serial solver has :mod:`fluid.compiled` (``Workspace.kernels``): the
kernels of :mod:`fluid.parallel_kernels` where there is a parallel form, bound to the chunks of
the solver's pair list, and every other kernel serial, unchanged.  Importing this module imports
numba (the parallel kernels are JIT-compiled; see :mod:`fluid.compiled`).
"""
from __future__ import annotations

import numba

from . import compiled
from . import parallel_kernels as threaded
from .params import ConfigError

#: chunks per thread: two colours of chunks, several each, to balance uneven chunks
CHUNKS_PER_THREAD = 8
#: no chunk narrower than this many particles (each must also be wider than the longest span)
MIN_CHUNK = 256


def chunk_count(n_real: int, threads: int, longest_span: int) -> int:
    """How many chunks of consecutive ranks the pair kernels use (1: serial)."""
    widest = max(MIN_CHUNK, longest_span + 1)
    return max(1, min(CHUNKS_PER_THREAD * threads, n_real // widest))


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

    def __init__(self, threads: int, ws):
        if threads > numba.config.NUMBA_NUM_THREADS:
            raise ConfigError(f"threads = {threads!r}: allowed is an integer in [1, "
                              f"{numba.config.NUMBA_NUM_THREADS}] (numba's NUMBA_NUM_THREADS)")
        self.threads = threads
        self._ws = ws

    def __getattr__(self, name):
        return getattr(compiled, name)  # a kernel without a parallel form: the serial one

    def use_threads(self) -> None:
        """numba's thread count is per calling thread: set it before advancing."""
        numba.set_num_threads(self.threads)

    @property
    def _ranks(self):
        return self._ws.pairs.chunk_ranks

    def summation_density(self, *args):
        threaded.summation_density(*args, self._ranks, self._ws.pairs.chunk_pairs)

    def pressure_and_artificial_viscosity(self, *args):
        threaded.pressure_and_artificial_viscosity(*args, self._ranks,
                                                   self._ws.pairs.chunk_pairs)

    def equation_of_state(self, *args):
        threaded.equation_of_state(*args, self._ranks)

    def rk_stage(self, *args):
        return threaded.rk_stage(*args, self._ranks)

    def time_step(self, *args):
        return threaded.time_step(*args, self._ranks)

    def mean_velocity_shift(self, *args):
        threaded.mean_velocity_shift(*args, self._ranks)

    def first_non_positive(self, *args):
        return threaded.first_non_positive(*args, self._ranks)

    def conserve_stage_pairs(self, *args, chunk_pairs):
        threaded.conserve_stage_pairs(*args, chunk_pairs)

    def keep_stage(self, *args):
        threaded.keep_stage(*args, self._ranks)

    def variable_smoothing_length(self, h, h0, rho0, rho, n_real, dim):
        if dim == 1:
            threaded.variable_smoothing_length(h, h0, rho0, rho, n_real, self._ranks)
        else:
            compiled.variable_smoothing_length(h, h0, rho0, rho, n_real, dim)
