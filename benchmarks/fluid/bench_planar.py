"""Planar solver performance: PySPH's own 2D gas examples side by side, and the cost per
particle-step from 1e3 to 1e6 particles.

Run:  .venv/bin/python benchmarks/fluid/bench_planar.py [--peer-python PATH]
          [--record-peer FILE | --reuse-peer FILE] [--repeats 3]
          [--part noh|sedov|scaling|threads|all] [--threads 2] [--sizes 100000 1000000]

The peers are ``pysph.examples.gas_dynamics.noh`` (its default CRKSPH scheme, 100 x 100 on
[-1, 1]^2, dt = 1e-3 to t = 0.6) and ``sedov`` (its default MPM scheme, its 10 816-particle
lattice, dt = 1e-4 to t = 0.1), unchanged, serial, free outer boundaries
(``benchmarks/fluid/planar_peer.py``).  They take minutes, so each runs once per benchmark run,
between the repeats of ours; ``--record-peer`` saves their results to a JSON file and
``--reuse-peer`` reads them back instead of running them (the output says so).  Both codes'
errors are computed here, by ``fluid.planar.measures``, against ``fluid.noh`` and
``fluid.sedov``.  Ours runs on the same problems (``fluid.planar.problems``) at the peer's
resolution and finer; "equal or better" is the coarsest of ours whose every criterion (Noh:
post-shock density and shock radius; Sedov: peak density, shock radius and L1(rho)) is at
least as close to the exact value as the peer's.  Times are time to solution (set-up +
integration, a warm process) against the peer's own "Run took"; CPU times beside them.

``--part threads`` (not in ``all``): a Sod channel of each size advanced over the same span
serially and with ``--threads``, alternately, from one saved state, after an untimed advance of
each (compiles the parallel kernels, grows the arrays): wall and CPU time per step (median
[min, max]), the speed-up pair by pair, CPU / (wall x threads), the load average during the
runs, and how far the threaded fields end from the serial ones.  On a shared machine a thread
that waits for a core shows as wall time above CPU / threads.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from fluid.noh import NohSolution
from fluid.planar import PlanarSolver
from fluid.planar.measures import noh_errors, sedov_errors
from fluid.planar.problems import NOH_TIME, SEDOV_TIME, noh, sedov, sod_channel
from fluid.sedov import SedovSolution

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planar_peer import record, reuse, run_example  # noqa: E402

CASES = {
    "noh": {
        "build": noh,
        "measure": noh_errors,
        "exact": NohSolution(),
        "t": NOH_TIME,
        "spacing": 0.02,
        "sides": (100, 140, 160, 200),
        "criteria": ("post_shock_error", "shock_radius_error"),
        "report": ("post_shock_error", "wall_heating_error", "shock_radius_error", "l1_rho"),
    },
    "sedov": {
        "build": sedov,
        "measure": sedov_errors,
        "exact": SedovSolution(5.0 / 3.0),
        "t": SEDOV_TIME,
        "spacing": 0.01,
        "sides": (104, 130),
        "criteria": ("peak_density_error", "shock_radius_error", "l1_rho"),
        "report": ("peak_density_error", "shock_radius_error", "l1_rho"),
    },
}


def ours(case: dict, side: int) -> dict:
    """Time to solution and errors of one run of ours."""
    start, cpu = time.perf_counter(), time.process_time()
    config, particles = case["build"](side)
    solver = PlanarSolver(config, particles)
    steps = solver.advance(case["t"])
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    f = solver.fields()
    errors = case["measure"](f["x"], f["y"], f["rho"], case["t"], case["exact"], config.spacing)
    return {"side": side, "n": f["x"].size, "seconds": seconds, "cpu_seconds": cpu, "steps": steps, **errors}


def peer_errors(case: dict, result: dict) -> dict:
    f = {k: np.array(v) for k, v in result["fields"].items()}
    if abs(result["t"] - case["t"]) > 1e-9:
        sys.exit(f"peer result at t = {result['t']}: expected {case['t']}")
    return case["measure"](f["x"], f["y"], f["rho"], case["t"], case["exact"], case["spacing"])


def fmt(errors: dict, keys) -> str:
    return " | ".join(f"{errors[k]:+.2%}" if k.endswith("error") else f"{errors[k]:.4g}" for k in keys)


def compare(name: str, peer: dict | None, repeats: int, python: str | None) -> dict | None:
    case = CASES[name]
    runs = {side: [] for side in case["sides"]}
    for k in range(repeats):  # the peer, when it runs here, runs after the first repeat
        for side in case["sides"]:
            runs[side].append(ours(case, side))
        if k == 0 and peer is None and python:
            print(f"running PySPH's {name} example once (minutes) ...", flush=True)
            peer = run_example(python, name)
    print(f"\n## {name}: ours vs PySPH ({repeats} repeats of ours, median; wall s and CPU s)")
    keys = case["report"]
    print("| code | particles | steps | time s | CPU s | " + " | ".join(keys) + " |")
    print("|---|---|---|---|---|" + "---|" * len(keys))
    peer_err = None
    if peer is not None:
        peer_err = peer_errors(case, peer)
        print(
            f"| PySPH {peer['module'].rsplit('.', 1)[1]} (default scheme) | {len(peer['fields']['x'])} "
            f"| {peer['steps']} | {peer['seconds']:.1f} | {peer['cpu_seconds']:.1f} (process) | "
            f"{fmt(peer_err, keys)} |"
        )
    chosen = None
    for side in case["sides"]:
        median = sorted(runs[side], key=lambda r: r["seconds"])[len(runs[side]) // 2]
        cpu = float(np.median([r["cpu_seconds"] for r in runs[side]]))
        spread = [round(r["seconds"], 1) for r in runs[side]]
        print(
            f"| ours {side} x {side} | {median['n']} | {median['steps']} | {median['seconds']:.1f} "
            f"{spread} | {cpu:.1f} | {fmt(median, keys)} |"
        )
        if peer_err and chosen is None and all(abs(median[k]) <= abs(peer_err[k]) for k in case["criteria"]):
            chosen = (side, median, cpu)
    if peer_err is not None:
        if chosen is None:
            print(f"none of ours reaches PySPH's error in every criterion {case['criteria']}")
        else:
            side, median, cpu = chosen
            print(
                f"equal or better error ({', '.join(case['criteria'])}): ours at {side} x {side}"
                f" in {median['seconds']:.1f} s against PySPH's {peer['seconds']:.1f} s: "
                f"{peer['seconds'] / median['seconds']:.1f}x shorter (CPU "
                f"{peer['cpu_seconds'] / cpu:.1f}x)"
            )
    return peer


def scaling(repeats: int) -> None:
    print(f"\n## Cost per particle-step (Sod channel, default scheme, median of {repeats})")
    print("| particles | steps | s/step | ns per particle-step | bytes per particle |")
    print("|---|---|---|---|---|")
    shapes = {1_000: (50, 20), 10_000: (200, 50), 100_000: (500, 200), 1_000_000: (1000, 1000)}
    per_step, memory, taken = {}, {}, {}
    for _ in range(repeats):
        for n, (cells, rows) in shapes.items():
            solver = PlanarSolver(sod_channel(cells, height_cells=rows))
            solver.advance(1e-9)  # warm: pair arrays grown to size
            steps_wanted = max(5, min(400, 3_000_000 // n))
            t_end = steps_wanted * 0.3 * 1.3 / cells / 2.0
            start = time.perf_counter()
            taken[n] = solver.advance(t_end)
            per_step.setdefault(n, []).append((time.perf_counter() - start) / taken[n])
            memory[n] = (solver._ws.nbytes() + solver._start.nbytes) / n
    cost = {n: float(np.median(v)) / n * 1e9 for n, v in per_step.items()}
    for n in shapes:
        print(f"| {n:,} | {taken[n]} | {np.median(per_step[n]):.3g} | {cost[n]:.0f} | {memory[n]:.0f} |")
    mean = float(np.mean(list(cost.values())))
    print(
        f"cost per particle-step within {min(cost.values()) / mean - 1:+.0%} ... "
        f"{max(cost.values()) / mean - 1:+.0%} of its mean ({mean:.0f} ns)"
    )


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.3g} [{min(values):.3g}, {max(values):.3g}]"


def threads(count: int, repeats: int, sizes: list[int]) -> None:
    print(f"\n## Threads: Sod channel, serial against {count} threads, {repeats} alternating repeats")
    print(
        "| particles | steps | serial s/step | threads s/step | speed-up | serial CPU/step | threads CPU/step "
        "| CPU / (wall x threads) | load | max relative difference |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        cells = 2 * int(round(np.sqrt(2.5 * n) / 2))  # 2.5 times as long as high, even: whole blocks
        rows = max(n // cells, 1)
        solvers = {t: PlanarSolver(sod_channel(cells, height_cells=rows, threads=t)) for t in (1, count)}
        for solver in solvers.values():
            solver.advance(2e-4)
        state = solvers[1].save_state()
        t_end = 2e-4 + max(3, 1_000_000 // n) * 0.3 * 1.3 / cells / 2.0
        wall, cpu, loads, fields = {1: [], count: []}, {1: [], count: []}, [], {}
        for _ in range(repeats):
            for t, solver in solvers.items():
                solver.restore_state(state)
                solver._ws.pairs.valid = False  # each searches its own bands
                loads.append(os.getloadavg()[0])
                start, cpu_start = time.perf_counter(), time.process_time()
                taken = solver.advance(t_end)
                wall[t].append((time.perf_counter() - start) / taken)
                cpu[t].append((time.process_time() - cpu_start) / taken)
                fields[t] = solver.fields()
        ratios = [a / b for a, b in zip(wall[1], wall[count])]
        speed = max(np.max(np.abs(fields[1]["u"])), np.max(np.abs(fields[1]["v"])))
        difference = max(
            float(
                np.max(np.abs(fields[count][k] - fields[1][k])) / (speed if k in "uv" else np.max(np.abs(fields[1][k])))
            )
            for k in ("x", "y", "u", "v", "rho", "e")
        )
        efficiency = statistics.median(cpu[count]) / (statistics.median(wall[count]) * count)
        print(
            f"| {n:,} | {taken} | {spread(wall[1])} | {spread(wall[count])} | {spread(ratios)} | "
            f"{statistics.median(cpu[1]):.3g} | {statistics.median(cpu[count]):.3g} | {efficiency:.2f} | "
            f"{min(loads):.1f}-{max(loads):.1f} | {difference:.1e} |",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer-python", default=os.environ.get("PYSPH_PYTHON"))
    parser.add_argument("--record-peer", default="", help="save the peer's results (JSON)")
    parser.add_argument("--reuse-peer", default="", help="read recorded peer results (JSON)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--part", default="all", choices=("noh", "sedov", "scaling", "threads", "all"))
    parser.add_argument("--threads", type=int, default=2, help="threads of --part threads")
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000], help="particles, --part threads")
    args = parser.parse_args()
    if args.repeats < 1:
        sys.exit(f"--repeats {args.repeats}: allowed is an integer >= 1")
    if args.peer_python and not Path(args.peer_python).exists():
        sys.exit(f"--peer-python {args.peer_python!r}: no such file")
    peers = {}
    if args.reuse_peer:
        peers = reuse(args.reuse_peer)
        print(f"PySPH results reused from {args.reuse_peer} (recorded earlier, not run now)")
    elif not args.peer_python:
        print(
            "PySPH peer skipped: give --peer-python or set PYSPH_PYTHON (the docstring of "
            "benchmarks/fluid/bench_sph.py says how to install it)"
        )
    if args.part == "threads":
        threads(args.threads, args.repeats, args.sizes)
        return
    ours(CASES["sedov"], 26)  # load the compiled kernels from numba's cache
    for name in ("noh", "sedov"):
        if args.part in (name, "all"):
            peer = compare(name, peers.get(name), args.repeats, None if args.reuse_peer else args.peer_python)
            if peer is not None:
                peers[name] = peer
                if args.record_peer:
                    record(peers, args.record_peer)
    if args.part in ("scaling", "all"):
        scaling(args.repeats)


if __name__ == "__main__":
    main()
