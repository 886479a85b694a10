"""Resident memory per fluid particle: the figure ``cosim.plan.resources.BYTES_PER_PARTICLE`` rests on.

Run:  .venv/bin/python benchmarks/fluid/bench_memory.py [--sizes 400000 1600000] [--steps 2]

Each size runs in a fresh process: a Sod solver (the default configuration) takes ``--steps``
steps, so that every work array, the neighbour lists and the conservative step's stage record
exist, and saves its state once (a coupled run keeps one saved state: the FMU's). The process
reports its peak resident set (``ru_maxrss``) and the bytes of the solver's own arrays; the
resident bytes per particle are the growth of the peak between two sizes, so the fixed part of
the process (interpreter, numpy, the compiled kernels) drops out.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = """
import json, resource, sys
from fluid import FluidConfig, GasRegion, SPHSolver
n, steps = int(sys.argv[1]), int(sys.argv[2])
solver = SPHSolver(FluidConfig(regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0),
                                        GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=n))
dt = 0.5 * solver._initial_step
for k in range(steps):
    solver.advance((k + 1) * dt)
saved = solver.save_state()
print(json.dumps({"n": n, "steps": solver.steps,
                  "peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
"""


def peak(n: int, steps: int) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(n), str(steps)], capture_output=True, text=True, check=True
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[400_000, 1_600_000])
    parser.add_argument("--steps", type=int, default=2)
    args = parser.parse_args(argv)
    rows = [peak(n, args.steps) for n in sorted(args.sizes)]
    print("| N | steps | peak resident set | growth per particle from the previous size |")
    print("|---|---|---|---|")
    previous = None
    for row in rows:
        growth = (
            "" if previous is None else f"{(row['peak_rss'] - previous['peak_rss']) / (row['n'] - previous['n']):.0f} B"
        )
        print(f"| {row['n']:,} | {row['steps']} | {row['peak_rss'] / 2**20:.1f} MiB | {growth} |")
        previous = row
    return 0


if __name__ == "__main__":
    sys.exit(main())
