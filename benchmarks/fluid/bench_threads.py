"""Threads (``FluidConfig.threads``) against the serial solver, 1e3 ... 1e6 particles.

Run:  .venv/bin/python benchmarks/fluid/bench_threads.py [--threads 2] [--repeats 5]
          [--sizes 1000 10000 100000 1000000]

Sod (default configuration), each size advanced over the same span serially, with the threaded
kernels on one thread (``numba.set_num_threads(1)``) and on ``--threads`` threads, alternately
(serial, threaded, serial, ...), after an untimed first advance of each (numba's JIT compiles
the parallel kernels; the pair arrays grow to size).  Per size, the first table gives the wall
time per step (median [min, max]), the speed-up (serial wall / threaded wall, pair by pair), the
process CPU time per step of the three, the threaded run's CPU over the serial one's (what the
threads cost beyond the serial work), CPU / (wall x threads) (below 1: a thread waited for a
core), the load average, and how far the threaded fields are from the serial ones after the span.
The second table splits each run's CPU time per step by kernel (one more advance of each, each
kernel call timed by the process's CPU clock; the serial run with its stage's kernels called one
by one, not fused into one call, :mod:`fluid.fused_stage`): where the threaded forms spend more
than the serial ones.  On a shared machine the wall speed-up is the machine's, not the solver's; the CPU
figures are not affected by a descheduled thread, except as spinning at a parallel region's end.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from typing import Any, Callable

import numba
import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver

SERIAL, ONE_THREAD = "serial", "threaded code, 1 thread"


def sod(n: int, threads: int) -> FluidConfig:
    return FluidConfig(
        regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
        n_particles=n,
        threads=threads,
    )


def span(n: int) -> float:
    """Enough steps for ~2e6 particle-steps (at least 8): the step is ~0.55 h/c on the dense side."""
    steps = max(8, 2_000_000 // n)
    return steps * 0.55 * 1.3 * (0.5 / (n * 8 / 9)) / 1.2


def make_solver(n: int, mode: str, threads: int) -> SPHSolver:
    """A solver of the mode: serial, the threaded kernels on one thread (their chunks those of
    ``threads`` threads), or on ``threads`` threads."""
    solver = SPHSolver(sod(n, 1 if mode == SERIAL else threads))
    if mode == ONE_THREAD:
        solver._ws.kernels.threads = 1  # numba.set_num_threads(1) at every advance
    return solver


class KernelClock:
    """CPU seconds per kernel: wraps the solver's kernel table, its pair list, ghosts and
    conservative step, each outermost call timed by ``time.process_time``."""

    def __init__(self, solver: SPHSolver) -> None:
        self.seconds: dict[str, float] = {}
        self._depth = 0
        ws = solver._ws
        inner = ws.kernels
        clock = self

        class Timed:
            def __getattr__(self, name: str) -> Any:
                value = getattr(inner, name)
                return clock.wrap(name, value) if callable(value) else value

        ws.kernels = Timed()
        ws.pairs.build = self.wrap("pair list (search and selection)", ws.pairs.build)
        ws.make_ghosts = self.wrap("mirror ghosts", ws.make_ghosts)
        record = solver._stage_record
        if record is not None:
            record.conserve = self.wrap("conservative energy step", record.conserve)

    def wrap(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            self._depth += 1
            start = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.seconds[name] = self.seconds.get(name, 0.0) + time.process_time() - start

        return timed


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.3g} [{min(values):.3g}, {max(values):.3g}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000, 1_000_000])
    args = parser.parse_args()
    threaded_mode = f"{args.threads} threads"
    modes = (SERIAL, ONE_THREAD, threaded_mode)
    print(
        f"## Threads: Sod, serial against the threaded code on 1 and {args.threads} threads, "
        f"median [min, max] of {args.repeats} alternating repeats (numba threading layer: see the end)"
    )
    print(
        "| N | steps | serial s/step | threads s/step | speed-up | serial CPU/step | 1-thread CPU/step | "
        "threads CPU/step | threads CPU / serial CPU | CPU / (wall x threads) | load | max relative difference |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    kernel_rows = []
    for n in args.sizes:
        t_end = span(n)
        solvers = {}
        for mode in modes:
            solver = make_solver(n, mode, args.threads)
            solver.advance(t_end / 20)
            solvers[mode] = solver
        start_state = solvers[SERIAL].save_state()
        wall: dict[str, list[float]] = {mode: [] for mode in modes}
        cpu: dict[str, list[float]] = {mode: [] for mode in modes}
        loads = []
        fields = {}
        for _ in range(args.repeats):
            for mode, solver in solvers.items():
                solver.restore_state(start_state)
                loads.append(os.getloadavg()[0])
                w0, c0 = time.perf_counter(), time.process_time()
                taken = solver.advance(t_end)
                wall[mode].append((time.perf_counter() - w0) / taken)
                cpu[mode].append((time.process_time() - c0) / taken)
                fields[mode] = solver.fields()
        serial, threaded = wall[SERIAL], wall[threaded_mode]
        speedups = [s / t for s, t in zip(serial, threaded)]
        median_cpu = {mode: statistics.median(cpu[mode]) for mode in modes}
        efficiency = median_cpu[threaded_mode] / (statistics.median(threaded) * args.threads)
        difference = max(
            float(np.max(np.abs(fields[mode][k] - fields[SERIAL][k])) / np.max(np.abs(fields[SERIAL][k])))
            for mode in modes[1:]
            for k in ("x", "rho", "u", "e")
        )
        print(
            f"| {n:,} | {taken} | {spread(serial)} | {spread(threaded)} | "
            f"{statistics.median(speedups):.2f} [{min(speedups):.2f}, {max(speedups):.2f}] | "
            f"{median_cpu[SERIAL]:.3g} | {median_cpu[ONE_THREAD]:.3g} | {median_cpu[threaded_mode]:.3g} | "
            f"{median_cpu[threaded_mode] / median_cpu[SERIAL]:.2f} | {efficiency:.2f} | "
            f"{statistics.median(loads):.1f} | {difference:.1e} |",
            flush=True,
        )
        kernel_rows.append((n, kernel_cpu(solvers, start_state, t_end)))
    print(f"\n## CPU time per step by kernel, us (one advance of each; {', '.join(modes)})")
    print(f"| N | kernel | {' | '.join(modes)} | threads / serial |")
    print("|---|---|---|---|---|---|")
    for n, per_kernel in kernel_rows:
        names = sorted(per_kernel[SERIAL], key=lambda k: -per_kernel[SERIAL][k])
        names += sorted(set().union(*per_kernel.values()) - set(names))
        for name in names:
            values = [per_kernel[mode].get(name, 0.0) for mode in modes]
            ratio = f"{values[-1] / values[0]:.2f}" if values[0] > 0 else "-"
            print(f"| {n:,} | {name} | {' | '.join(f'{v * 1e6:.0f}' for v in values)} | {ratio} |")
    print(f"\nnumba threading layer: {numba.threading_layer()}, NUMBA_NUM_THREADS = {numba.config.NUMBA_NUM_THREADS}")


def kernel_cpu(solvers: dict[str, SPHSolver], state: dict, t_end: float) -> dict[str, dict[str, float]]:
    """CPU seconds per step by kernel, each mode's solver advanced once more from ``state``
    (then untimed again: the wrappers stay on these solvers, which are not timed after)."""
    out = {}
    for mode, solver in solvers.items():
        solver.restore_state(state)
        solver._fused_stage = None  # each kernel called, and timed, on its own
        clock = KernelClock(solver)
        c0 = time.process_time()
        taken = solver.advance(t_end)
        total = time.process_time() - c0
        per_step = {name: seconds / taken for name, seconds in clock.seconds.items()}
        per_step["whole step (all of the above, Python)"] = total / taken
        out[mode] = per_step
    return out


if __name__ == "__main__":
    main()
