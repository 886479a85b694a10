"""Time to solution of this checkout's fluid/ against an earlier commit's, interleaved.

Run:  .venv/bin/python benchmarks/fluid/ab_cost.py --baseline fa5d83b [--repeats 5] [--sizes 396 3204]
          [--runs-per-process 1]

The baseline's ``fluid/`` is exported (``git archive``) into a temporary folder and imported from
there in its own processes; each repeat runs baseline and current one after the other (ABAB...),
so a change in the machine's load hits both.  Each run: Sod on [-0.5, 0.5] to t = 0.15, default
configuration, in a warm process (one short run first to load the compiled kernels), set-up +
advance timed (process CPU time; with ``--runs-per-process K`` the least of K runs: steadier on a
loaded machine); also the CFL steps and L1(rho).  Prints median [min, max] of
each, the ratio current / baseline pair by pair, and the CPU per step.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RUN = r"""
import json, sys, time
from fluid import FluidConfig, GasRegion, SPHSolver
from fluid.riemann import solve_riemann
from fluid.verification import l1_error
n = int(sys.argv[1])
def config(n):
    return FluidConfig(regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
                       n_particles=n)
SPHSolver(config(50)).advance(0.01)  # load the compiled kernels
runs = []
for _ in range(int(sys.argv[2])):
    start, cpu = time.perf_counter(), time.process_time()
    solver = SPHSolver(config(n))
    solver.advance(0.15)
    runs.append((time.process_time() - cpu, time.perf_counter() - start))
cpu, wall = min(runs)
f = solver.fields()
exact = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)).sample(f["x"], 0.15)
print(json.dumps({"wall": wall, "cpu": cpu, "steps": solver.steps, "l1": l1_error(f["rho"], exact.rho)}))
"""


def run(path: Path, n: int, runs: int) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", RUN, str(n), str(runs)],
        cwd=path,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(path)},
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="commit whose fluid/ is the baseline")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[396, 3204])
    parser.add_argument(
        "--runs-per-process", type=int, default=1, help="runs in each process, the least CPU time of them reported"
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        base = Path(scratch)
        archive = subprocess.run(
            ["git", "archive", args.baseline, "fluid"], cwd=ROOT, capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        print(
            f"| N | baseline {args.baseline}: CPU s, median [min, max] | current: CPU s, median [min, max] | "
            "current / baseline, pair by pair | CPU us per step, base / current (medians) | steps base / current "
            "| L1(rho) base / current |"
        )
        print("|---|---|---|---|---|---|")
        for n in args.sizes:
            rows = {"base": [], "current": []}
            for _ in range(args.repeats):
                rows["base"].append(run(base, n, args.runs_per_process))
                rows["current"].append(run(ROOT, n, args.runs_per_process))
            cpu = {k: [r["cpu"] for r in v] for k, v in rows.items()}
            ratios = [c / b for b, c in zip(cpu["base"], cpu["current"])]
            b, c = rows["base"][0], rows["current"][0]
            per_step = {k: 1e6 * statistics.median(cpu[k]) / rows[k][0]["steps"] for k in rows}
            print(
                f"| {n} | {spread(cpu['base'])} | {spread(cpu['current'])} | {spread(ratios)} | "
                f"{per_step['base']:.1f} / {per_step['current']:.1f} | {b['steps']} / {c['steps']} | "
                f"{b['l1']:.4e} / {c['l1']:.4e} |",
                flush=True,
            )


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.4g} [{min(values):.4g}, {max(values):.4g}]"


if __name__ == "__main__":
    main()
