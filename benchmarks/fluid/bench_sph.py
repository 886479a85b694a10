"""SPH solver performance: against PySPH's Sod (at its own step and at its largest accurate one),
in a warm and in a fresh process; cost per particle-step from 1e2 to 1e6 particles.

Run:  .venv/bin/python benchmarks/fluid/bench_sph.py [--peer-python PATH] [--repeats 3]
          [--peer-steps FILE.json] [--skip-scaling]

The peer (PySPH 1.0b2, ``pysph.examples.gas_dynamics.sod_shocktube``, default ADKE scheme, to
t = 0.15) runs in its own virtual environment, given by ``--peer-python`` or the
``PYSPH_PYTHON`` environment variable (``benchmarks/fluid/pysph_peer.py`` says how to install
it).  It runs at its example's step (1e-4) and at the largest step whose L1(rho) stays within
10 % of that one's, which this benchmark searches for (``pysph_peer.tuned_step``); the search
takes minutes, so ``--peer-steps FILE.json`` records it there and reads it back on later runs
(the timings are always measured anew).  Both codes solve the same problem (Sod on [-0.5, 0.5],
equal-mass particles, t = 0.15), and both errors are computed here by
``fluid.verification.l1_error`` against ``fluid.riemann``.  The machine is shared, so every
timed run is repeated (interleaved) and the median reported with the spread; the CPU-time ratio
(PySPH's process CPU less that of a one-step run, i.e. without its import and set-up, against
ours) is printed beside the wall-time ratio as a check less sensitive to load.  The fresh-process
ratio compares whole processes, interpreter start-up and imports included.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from pysph_peer import EXACT, PEER_SIZES, SOD_TIME, peer_sod, tuned_steps

from fluid import FluidConfig, GasRegion, SPHSolver
from fluid.verification import l1_error

#: our variants timed against the peer: the defaults, and the defaults before the step study
OURS = {"default (SSP-RK3, Courant 1.0)": {}, "SSP-RK2, Courant 0.3": {"integrator": "ssp_rk2", "courant": 0.3}}
FRESH = """
import json, sys, time
start = time.perf_counter()
from fluid import FluidConfig, GasRegion, SPHSolver
solver = SPHSolver(FluidConfig(regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0),
                                        GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
                               n_particles=int(sys.argv[1])))
solver.advance(0.15)
print(json.dumps({"in_process": time.perf_counter() - start}))
"""


def sod(n: int, **overrides) -> FluidConfig:
    return FluidConfig(
        regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=n, **overrides
    )


def our_sod(n: int, **overrides) -> dict:
    """Time to solution (set-up + advance) in a warm process, and the reuse of the search."""
    start, cpu = time.perf_counter(), time.process_time()
    solver = SPHSolver(sod(n, **overrides))
    steps = solver.advance(SOD_TIME)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    f = solver.fields()
    stages = solver.diagnostics()["evaluations"]["neighbour_search"]
    return {
        "n": n,
        "seconds": seconds,
        "cpu_seconds": cpu,
        "steps": steps,
        "l1_rho": l1_error(f["rho"], EXACT.sample(f["x"], SOD_TIME).rho),
        "particle_steps_per_s": n * steps / seconds,
        "searches_per_stage": solver._ws.pairs.searches / stages,
    }


def median_run(runs: list) -> dict:
    """The run of median time (the machine is shared: single runs vary by tens of per cent)."""
    return sorted(runs, key=lambda r: r["seconds"])[len(runs) // 2]


def median_of(runs: list, key: str) -> float:
    return float(np.median([r[key] for r in runs]))


def our_fresh_process(n: int) -> dict:
    """Our Sod in a new interpreter: the whole process's wall time, measured from outside."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", FRESH, str(n)], capture_output=True, text=True, check=True)
    return {"seconds": time.perf_counter() - start, "in_process": json.loads(done.stdout)["in_process"]}


def spread(runs: list, key: str = "seconds") -> str:
    values = sorted(r[key] for r in runs)
    return f"{values[len(values) // 2]:.3f} [{values[0]:.3f}, {values[-1]:.3f}]"


def compare_with_peer(python: str | None, repeats: int, steps_file: str | None) -> None:
    print(
        f"\n## Sod, t = 0.15: this solver vs PySPH (same run, serial, median [min, max] of "
        f"{repeats} interleaved repeats)"
    )
    if python is None:
        print(
            "PySPH peer skipped: give --peer-python or set PYSPH_PYTHON (see "
            "benchmarks/fluid/pysph_peer.py for the install commands)."
        )
    tuned = tuned_steps(python, PEER_SIZES, steps_file) if python else {}
    runs = {}
    for _ in range(repeats):  # interleaved, so that a busy spell of the machine hits all alike
        for n in PEER_SIZES:
            if python:
                runs.setdefault((n, "peer"), []).append(peer_sod(python, n))
                runs.setdefault((n, "tuned"), []).append(peer_sod(python, n, tuned[n]["step"]))
            for label, overrides in OURS.items():
                runs.setdefault((n, label), []).append(our_sod(n, **overrides))
            runs.setdefault((n, "fresh"), []).append(our_fresh_process(n))
    for n in PEER_SIZES:
        print()
        for key in ("peer", "tuned") if python else ():
            peer = median_run(runs[(n, key)])
            what = (
                "its own step 1e-4"
                if key == "peer"
                else f"its largest accurate step {tuned[n]['step']:.4g} (L1 within 10 % of 1e-4's)"
            )
            print(
                f"N = {n}: PySPH ADKE at {what}: {spread(runs[(n, key)])} s solve, process "
                f"{spread(runs[(n, key)], 'process_seconds')} s, solve CPU "
                f"{median_of(runs[(n, key)], 'cpu_seconds'):.3f} s, {peer['steps']} steps, "
                f"L1(rho) = {peer['l1_rho']:.3e}, {peer['particle_steps_per_s']:.3g} "
                f"particle-steps/s, h/dx on the dense side {peer['h_over_dx_dense']:.2f}"
            )
        for label in OURS:
            ours = median_run(runs[(n, label)])
            line = (
                f"N = {n}: ours, {label}: {spread(runs[(n, label)])} s, {ours['steps']} steps, "
                f"L1(rho) = {ours['l1_rho']:.3e}, {ours['particle_steps_per_s']:.3g} "
                f"particle-steps/s, full searches on {100 * ours['searches_per_stage']:.1f} % "
                "of the stages"
            )
            for key in ("peer", "tuned") if python else ():
                peer = median_run(runs[(n, key)])
                ratios = [p["seconds"] / o["seconds"] for p, o in zip(runs[(n, key)], runs[(n, label)])]
                cpu = median_of(runs[(n, key)], "cpu_seconds") / median_of(runs[(n, label)], "cpu_seconds")
                line += (
                    f"; vs PySPH {key}: {np.median(ratios):.1f}x [{min(ratios):.1f}, "
                    f"{max(ratios):.1f}] shorter (CPU {cpu:.1f}x), L1 "
                    f"{ours['l1_rho'] / peer['l1_rho']:.2f} of its"
                )
            print(line)
        fresh = runs[(n, "fresh")]
        line = (
            f"N = {n}: ours in a fresh process: {spread(fresh)} s from start to exit "
            f"({spread(fresh, 'in_process')} s of it from import to the solution)"
        )
        for key in ("peer", "tuned") if python else ():
            ratios = [p["process_seconds"] / o["seconds"] for p, o in zip(runs[(n, key)], fresh)]
            line += f"; PySPH {key}'s process / ours: {np.median(ratios):.1f}x [{min(ratios):.1f}, {max(ratios):.1f}]"
        print(line)
        if python:  # fewest of our particles reaching the tuned PySPH's error, default config
            target = median_run(runs[(n, "tuned")])
            for m in (100, 150, 200, 300, 400, 600, 800, 1200, 1600, 2400, 3200):
                ours = median_run([our_sod(m) for _ in range(repeats)])
                if ours["l1_rho"] <= target["l1_rho"]:
                    print(
                        f"  equal accuracy: ours with N = {m} reaches L1 = "
                        f"{ours['l1_rho']:.3e} <= the tuned PySPH's in {ours['seconds']:.3f} s: "
                        f"{target['seconds'] / ours['seconds']:.0f}x shorter"
                    )
                    break


def where_the_time_goes() -> None:
    """Per-component time of a stage (the solver's own counters), default configuration, its
    stage's kernels called one by one (not fused into one call: :mod:`fluid.fused_stage`)."""
    print(
        "\n## Where the time goes (default configuration, per stage = one right-hand side; the "
        "stage's kernels called one by one, not fused, so that each is timed)"
    )
    print("| N | component | us per stage | ns per particle and stage | share |")
    print("|---|---|---|---|---|")
    for n, t_end in ((3204, SOD_TIME), (100_000, 2e-4)):
        solver = SPHSolver(sod(n))
        solver._fused_stage = None
        solver.advance(1e-9)
        solver._seconds.clear()
        solver._evaluations.clear()
        start = time.perf_counter()
        solver.advance(t_end)
        wall = time.perf_counter() - start
        d = solver.diagnostics()
        stages = d["evaluations"]["pressure"]
        parts = sorted(d["seconds"].items(), key=lambda kv: -kv[1])
        parts.append(
            (
                "rest (equation of state, RK update, step limits, conservative energy step, Python)",
                wall - sum(d["seconds"].values()),
            )
        )
        for name, seconds in parts:
            print(
                f"| {n:,} | {name} | {seconds / stages * 1e6:.1f} | "
                f"{seconds / stages / n * 1e9:.1f} | {100 * seconds / wall:.0f} % |"
            )


def workspace_bytes(solver: SPHSolver) -> int:
    ws = solver._ws
    arrays = [v for v in vars(ws).values() if isinstance(v, np.ndarray)]
    arrays += [v for v in vars(ws.pairs).values() if isinstance(v, np.ndarray)]
    arrays += list(solver._start.values())
    record = getattr(solver, "_stage_record", None)  # the conservative energy step's
    if record is not None:
        arrays += [v for v in vars(record).values() if isinstance(v, np.ndarray)]
    return sum(a.nbytes for a in arrays)


def scaling(repeats: int) -> None:
    print(f"\n## Cost per particle-step (Sod set-up, default configuration, median of {repeats} interleaved repeats)")
    sizes = (100, 1_000, 10_000, 100_000, 1_000_000)
    per_step = {n: [] for n in sizes}
    memory, taken = {}, {}
    for _ in range(repeats):
        for n in sizes:
            solver = SPHSolver(sod(n))
            solver.advance(1e-9)  # warm: pair arrays grown to size
            # dt ~ courant h / (1.6 c) with h = 1.3 dx on the dense side; enough steps for ~3e6
            # particle-steps (at least 12, at most 2000), so that small N is timed long enough
            dx = 0.5 / (n * 8 / 9)
            steps_wanted = min(2000, max(12, 3_000_000 // n))
            t_end = steps_wanted * solver.config.courant * 1.3 * dx / (1.6 * 1.2)
            start = time.perf_counter()
            taken[n] = solver.advance(t_end)
            per_step[n].append((time.perf_counter() - start) / taken[n])
            memory[n] = workspace_bytes(solver) / n
    print("| N | steps | s/step | ns per particle-step | bytes per particle |")
    print("|---|---|---|---|---|")
    median = {n: float(np.median(per_step[n])) for n in sizes}
    for n in sizes:
        print(f"| {n:,} | {taken[n]} | {median[n]:.3g} | {median[n] / n * 1e9:.0f} | {memory[n]:.0f} |")
    marginal = median[100_000] / 100_000
    print(
        f"Fixed cost per step: {(median[100] - 100 * marginal) * 1e6:.1f} us (s/step at "
        f"N = 100 less 100 times the cost per particle-step at N = 100,000)"
    )


def dispatch_cost() -> None:
    """Fixed cost of one compiled call from the Python stage loop, and calls per stage."""
    from fluid.step_kernels import cfl_step

    h = np.ones(2)
    cfl_step(h, h, 2, 0.3)
    calls = 100_000
    start = time.perf_counter()
    for _ in range(calls):
        cfl_step(h, h, 2, 0.3)
    per_call = (time.perf_counter() - start) / calls
    solver = SPHSolver(sod(100))
    solver.advance(0.01)
    d = solver.diagnostics()
    stages = d["evaluations"]["pressure"]
    timed = sum(d["evaluations"].values()) / stages
    print(
        f"\n## Fixed cost: {per_call * 1e6:.2f} us per compiled call with 4 arguments; "
        f"{timed:.1f} timed component calls per stage (+ equation of state and RK update), "
        "at N = 100: "
        f"{sum(d['seconds'].values()) / stages * 1e6:.1f} us per stage in the components"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--peer-python",
        default=os.environ.get("PYSPH_PYTHON"),
        help="python of a virtual environment with pysph installed",
    )
    parser.add_argument(
        "--repeats", type=int, default=3, help="interleaved repeats of each timed Sod run (median reported)"
    )
    parser.add_argument(
        "--peer-steps", metavar="FILE.json", help="record PySPH's tuned steps here (searched only if it lacks them)"
    )
    parser.add_argument("--skip-scaling", action="store_true")
    args = parser.parse_args()
    if args.repeats < 1:
        sys.exit(f"--repeats {args.repeats}: allowed is an integer >= 1")
    SPHSolver(sod(50)).advance(0.01)  # load the compiled kernels from numba's cache
    if args.peer_python and not Path(args.peer_python).exists():
        sys.exit(f"--peer-python {args.peer_python!r}: no such file")
    compare_with_peer(args.peer_python, args.repeats, args.peer_steps)
    dispatch_cost()
    where_the_time_goes()
    if not args.skip_scaling:
        scaling(args.repeats)


if __name__ == "__main__":
    main()
