"""The search's neighbour ranges and the mirror ghosts: serial kernels against their parallel forms.

Run:  .venv/bin/python benchmarks/fluid/bench_parallel_search.py [--threads 2] [--repeats 21]
          [--sizes 10000 100000 1000000]

Sod (default configuration) advanced a little on ``--threads`` threads; on its state the serial
kernel and the parallel form of each are called alternately (serial, parallel, serial, ...; the
order swapped every other repeat), each call timed by the wall clock: median [min, max] in us
and the parallel / serial ratio of the medians.  The ghosts include the largest h they reach
by (``Workspace.ghost_reach``).  Both forms give the same results (checked here on each call).
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any, Callable

import numpy as np
from bench_threads import sod, span

from fluid import SPHSolver, compiled
from fluid.parallel_kernels import largest, make_mirror_ghosts
from fluid.parallel_pairs import count_ranges


def forms(solver: SPHSolver) -> dict[str, tuple[Callable[[], Any], Callable[[], Any]]]:
    """Per kernel: (serial call, parallel call), each returning what is compared."""
    ws = solver._ws
    pairs = ws.pairs
    ranks = pairs.chunk_ranks
    n = ws.n_real
    ranges = (ws.x, ws.h, pairs.order, n, pairs.skin * ws.support)
    outs = [np.zeros(n, dtype=np.int64) for _ in range(3)] + [np.zeros(2, dtype=np.int64)]
    walls = (ws.wall_x, ws.wall_v, ws.wall_active)
    fields = (ws.x, ws.v, ws.m, ws.e, ws.h, ws.rho)
    chunks = pairs.chunk_ranks.size - 1

    def serial_ghosts() -> Any:
        reach = ws.support * compiled.largest(ws.h, n)
        g = compiled.make_mirror_ghosts(*fields, n, *walls, reach, ws.ghost_src, ws.ghost_side)
        return g, ws.ghost_src[:g].copy()

    def parallel_ghosts() -> Any:
        reach = ws.support * largest(ws.h, n, ranks)
        g = make_mirror_ghosts(*fields, n, *walls, reach, ws.ghost_src, ws.ghost_side, ranks)
        return g, ws.ghost_src[:g].copy()

    return {
        "count_ranges": (
            lambda: (compiled.count_ranges(*ranges, *outs), [a.copy() for a in outs]),
            lambda: (count_ranges(*ranges, *outs, chunks), [a.copy() for a in outs]),
        ),
        "mirror ghosts and their reach": (serial_ghosts, parallel_ghosts),
    }


def same(a: Any, b: Any) -> bool:
    if isinstance(a, (tuple, list)):
        return all(same(x, y) for x, y in zip(a, b))
    return bool(np.array_equal(a, b))


def spread(values: list[float]) -> str:
    return f"{statistics.median(values) * 1e6:.0f} [{min(values) * 1e6:.0f}, {max(values) * 1e6:.0f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    args = parser.parse_args()
    print(f"## Serial kernel against its parallel form on {args.threads} threads, us, median [min, max]")
    print("| N | chunks | kernel | serial | parallel | parallel / serial |")
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        solver = SPHSolver(sod(n, args.threads))
        solver.advance(span(n) / 20)
        solver._ws.kernels.use_threads()
        for name, (serial, parallel) in forms(solver).items():
            times: dict[str, list[float]] = {"serial": [], "parallel": []}
            for repeat in range(args.repeats + 1):
                calls = [("serial", serial), ("parallel", parallel)][:: 1 if repeat % 2 else -1]
                results = []
                for label, call in calls:
                    start = time.perf_counter()
                    results.append(call())
                    if repeat > 0:  # the first: numba compiles
                        times[label].append(time.perf_counter() - start)
                if not same(*results):
                    raise AssertionError(f"{name}: the parallel form differs from the serial kernel at N = {n}")
            ratio = statistics.median(times["parallel"]) / statistics.median(times["serial"])
            print(
                f"| {n:,} | {solver._ws.pairs.chunk_ranks.size - 1} | {name} | {spread(times['serial'])} | "
                f"{spread(times['parallel'])} | {ratio:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
