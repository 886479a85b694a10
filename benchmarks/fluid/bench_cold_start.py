"""Cold start: a fresh process from ``import fluid`` to its first step, warm and with empty caches.

Run:  .venv/bin/python benchmarks/fluid/bench_cold_start.py [--repeats 7] [--peer-python PATH]
          [--empty]

Warm: the kernel cache holds the ahead-of-time module (:mod:`fluid.compiled`; numba's cache for
the JIT).  Each repeat starts new interpreters, alternately: the AOT kernels (the default), numba's
JIT kernels (``FSI_FMI_KERNELS=jit``) and, with ``--peer-python``, PySPH's Sod for one step of
1e-4.  Two times per process: from before ``import fluid`` to the end of the first step of a
396-particle Sod (measured inside), and the whole process from outside (interpreter start-up,
site packages, exit).  With ``--empty``, one more run of each kind into empty caches (the first
run on a new machine: the AOT module built, or numba compiling).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

FIRST_STEP = """
import time
start = time.perf_counter()
import fluid
from fluid import FluidConfig, GasRegion, SPHSolver
solver = SPHSolver(FluidConfig(regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0),
                                        GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=396))
solver.advance(1e-9)
import json, sys
print(json.dumps({"seconds": time.perf_counter() - start, "source": fluid.compiled.SOURCE,
                  "numba_imported": "numba" in sys.modules}))
"""


def fresh(env: dict) -> dict:
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", FIRST_STEP], capture_output=True, text=True, env={**os.environ, **env}, check=True
    )
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["process"] = time.perf_counter() - start
    return result


def peer_first_step(python: str) -> dict:
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run(
            [
                python,
                "-m",
                "pysph.examples.gas_dynamics.sod_shocktube",
                "--nl",
                "352",
                "-d",
                out,
                "--tf",
                "1e-4",
                "--pfreq",
                "100000",
            ],
            capture_output=True,
            check=True,
        )
        return {"process": time.perf_counter() - start}


def spread(values) -> str:
    values = sorted(values)
    return f"{statistics.median(values):.3f} [{values[0]:.3f}, {values[-1]:.3f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--peer-python", default=os.environ.get("PYSPH_PYTHON"))
    parser.add_argument("--empty", action="store_true")
    args = parser.parse_args()
    kinds = {"AOT kernels (default)": {}, "JIT kernels (FSI_FMI_KERNELS=jit)": {"FSI_FMI_KERNELS": "jit"}}
    for env in kinds.values():  # warm both caches
        fresh(env)
    runs = {name: [] for name in kinds}
    peer = []
    for _ in range(args.repeats):
        for name, env in kinds.items():
            runs[name].append(fresh(env))
        if args.peer_python:
            peer.append(peer_first_step(args.peer_python))
    print(
        f"## Fresh process, 396-particle Sod: median [min, max] of {args.repeats} alternating "
        f"repeats; load average {os.getloadavg()[0]:.1f}"
    )
    print("| kernels | import to first step, s | whole process, s | numba imported |")
    print("|---|---|---|---|")
    for name, rows in runs.items():
        print(
            f"| {name} | {spread(r['seconds'] for r in rows)} | "
            f"{spread(r['process'] for r in rows)} | {rows[0]['numba_imported']} |"
        )
    if peer:
        print(f"| PySPH 1.0b2, one step of its Sod (whole process) | — | {spread(r['process'] for r in peer)} | — |")
    if args.empty:
        print("\n## First run with empty caches (one run each)")
        for name, env in kinds.items():
            with tempfile.TemporaryDirectory() as cache:
                result = fresh({**env, "NUMBA_CACHE_DIR": cache})
            print(f"- {name}: {result['seconds']:.1f} s from import to the first step ({result['source']})")


if __name__ == "__main__":
    main()
