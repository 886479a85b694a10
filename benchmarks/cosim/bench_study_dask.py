"""A study of short runs on a real Dask cluster against the same study in local processes.

Run:  .venv/bin/python benchmarks/cosim/bench_study_dask.py [--workers 2] [--repeats 3] [--runs 12]

Starts a ``dask scheduler`` and ``dask worker ADDRESS --nworkers W --nthreads 1``, as users start
them, then times the whole ``cosim study`` command, ``--scheduler ADDRESS`` against ``-j W``,
alternately (ABAB...), each time into a fresh output folder (no cache hits): wall and CPU time of
the command (children included; the Dask workers' CPU is not the command's, so only the wall
ratio compares like with like). The study: the seed tube with rigid ends (no structure), 0.1 ms of
gas, ``--runs`` particle counts from 100 up, one repeat each, against the exact solution.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def study_text(runs: int) -> str:
    counts = ", ".join(str(100 + 10 * k) for k in range(runs))
    return f"""
name: short_runs
scenario: {ROOT / "scenarios" / "shock_tube_rigid.yaml"}
set: {{end_time: 1.0e-4, output.snapshot_times: [1.0e-4]}}
axes:
  - key: fluid.n_particles
    values: [{counts}]
repeats: 1
reference: {{exact: true}}
"""


def wait_for_workers(address: str, count: int, timeout: float = 60.0) -> None:
    from distributed import Client

    with Client(address, timeout=timeout) as client:
        client.wait_for_workers(count, timeout=timeout)


def timed(command: list, cwd: Path) -> tuple:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime + after.ru_stime) - (usage.ru_utime + usage.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--runs", type=int, default=12)
    args = parser.parse_args()
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    cluster = [
        subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--port", str(port), "--dashboard-address", ":0"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        try:
            time.sleep(2.0)
            cluster.append(
                subprocess.Popen(
                    [
                        str(BIN / "dask"),
                        "worker",
                        address,
                        "--nworkers",
                        str(args.workers),
                        "--nthreads",
                        "1",
                        "--dashboard-address",
                        ":0",
                    ],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    cwd=scratch,
                )
            )
            wait_for_workers(address, args.workers)
            study = scratch / "study.yaml"
            study.write_text(study_text(args.runs))
            cosim = str(BIN / "cosim")
            commands = {
                "dask": [cosim, "study", str(study), "--scheduler", address],
                "local": [cosim, "study", str(study), "-j", str(args.workers)],
            }
            times = {name: [] for name in commands}
            for repeat in range(args.repeats + 1):  # the first round warms both (not counted)
                for name, command in commands.items():
                    out = scratch / f"{name}-{repeat}"
                    result = timed([*command, "-o", str(out)], scratch)
                    if repeat:
                        times[name].append(result)
                    shutil.rmtree(out, ignore_errors=True)
        finally:
            for process in reversed(cluster):
                process.terminate()
                process.wait(timeout=30)
    print(
        f"## A study of {args.runs} short runs: Dask ({args.workers} workers x 1 thread, real "
        f"scheduler) against -j {args.workers}; {args.repeats} alternating repeats"
    )
    print("| executor | wall s: median [min, max] | command CPU s (median) |")
    print("|---|---|---|")
    for name, rows in times.items():
        walls = [w for w, _ in rows]
        print(
            f"| {name} | {statistics.median(walls):.2f} [{min(walls):.2f}, {max(walls):.2f}] | "
            f"{statistics.median(c for _, c in rows):.2f} |"
        )
    ratios = [dask[0] / local[0] for dask, local in zip(times["dask"], times["local"])]
    print(
        f"wall ratio Dask / local, pair by pair: median {statistics.median(ratios):.2f} "
        f"[{min(ratios):.2f}, {max(ratios):.2f}]; load average {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
