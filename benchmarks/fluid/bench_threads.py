"""Threads (``FluidConfig.threads``) against the serial solver, 1e3 ... 1e6 particles.

Run:  .venv/bin/python benchmarks/fluid/bench_threads.py [--threads 2] [--repeats 5]
          [--sizes 1000 10000 100000 1000000]

Sod (default configuration), each size advanced over the same span serially and with threads,
alternately (serial, threaded, serial, ...), after an untimed first advance of each (numba's JIT
compiles the parallel kernels; the pair arrays grow to size).  Per size: wall time per step
(median [min, max]), the speed-up (serial wall / threaded wall, pair by pair), the process CPU
time per step (a threaded run that waits for a descheduled thread shows CPU well above wall x
threads... or wall well above CPU / threads), the load average, and how far the threaded fields
are from the serial ones after the span.  The machine is shared: a speed-up measured while other
processes hold the cores is the machine's, not the solver's; the CPU columns tell them apart.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000, 1_000_000])
    args = parser.parse_args()
    print(
        f"## Threads: Sod, serial against {args.threads} threads, median [min, max] of "
        f"{args.repeats} alternating repeats"
    )
    print(
        "| N | steps | serial s/step | threads s/step | speed-up | serial CPU/step | threads "
        "CPU/step | CPU / (wall x threads) | load | max relative difference |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        t_end = span(n)
        solvers = {}
        for threads in (1, args.threads):
            solver = SPHSolver(sod(n, threads))
            solver.advance(t_end / 20)
            solvers[threads] = solver
        start_state = solvers[1].save_state()
        wall = {1: [], args.threads: []}
        cpu = {1: [], args.threads: []}
        loads = []
        fields = {}
        for _ in range(args.repeats):
            for threads, solver in solvers.items():
                solver.restore_state(start_state)
                loads.append(os.getloadavg()[0])
                w0, c0 = time.perf_counter(), time.process_time()
                taken = solver.advance(t_end)
                wall[threads].append((time.perf_counter() - w0) / taken)
                cpu[threads].append((time.process_time() - c0) / taken)
                fields[threads] = solver.fields()
        serial, threaded = wall[1], wall[args.threads]
        speedups = [s / t for s, t in zip(serial, threaded)]
        efficiency = statistics.median(cpu[args.threads]) / (statistics.median(threaded) * args.threads)
        difference = max(
            float(np.max(np.abs(fields[args.threads][k] - fields[1][k])) / np.max(np.abs(fields[1][k])))
            for k in ("x", "rho", "u", "e")
        )

        def spread(values):
            return f"{statistics.median(values):.3g} [{min(values):.3g}, {max(values):.3g}]"

        print(
            f"| {n:,} | {taken} | {spread(serial)} | {spread(threaded)} | "
            f"{statistics.median(speedups):.2f} [{min(speedups):.2f}, {max(speedups):.2f}] | "
            f"{statistics.median(cpu[1]):.3g} | {statistics.median(cpu[args.threads]):.3g} | "
            f"{efficiency:.2f} | {statistics.median(loads):.1f} | {difference:.1e} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
