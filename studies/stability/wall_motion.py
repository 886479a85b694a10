"""How the fluid moves its wall inside a coupling step: ``coupling.wall_motion`` linear vs hermite.

The master sends the fluid the wall's state (q, v) at communication points; the fluid FMU moves
its wall between two of them either with position and velocity each linear in t (``linear``: the
velocity is then not the derivative of the position, so the gas receives ``int F v dt`` instead
of ``int F dq``) or along the cubic Hermite through both positions and velocities (``hermite``).
Measured here, for each of the staggered scheme's structural predictors:

``seed``   the seed case (``scenarios/seed_piston.yaml``, 500 particles, 30 ms) with CSS at four
           coupling steps: the piston displacement error against a fine reference (CSS, 2nd-order
           predictor, hermite, H / 32 of the coarsest), its observed order in H, and the energy
           balance error (:mod:`cosim.energy_balance`, relative to the gross wall work);
``stiff``  the stiff-spring hard case (``scenarios/hard/stiff_spring.yaml``) with implicit
           coupling at 200 and 800 particles: the energy balance error.

Usage::

    python studies/stability/wall_motion.py seed [--workers 2]
    python studies/stability/wall_motion.py stiff [--workers 2]
    python studies/stability/wall_motion.py tables

Each sweep writes ``studies/stability/results/wall_motion_<what>.json`` and prints its table.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RESULTS = Path(__file__).resolve().parent / "results"
SEED = ROOT / "scenarios" / "seed_piston.yaml"
STIFF = ROOT / "scenarios" / "hard" / "stiff_spring.yaml"
MOTIONS = ("linear", "hermite")
PREDICTORS = ("none", "first_order", "second_order")
STEPS = (6e-5, 3e-5, 1.5e-5, 7.5e-6)
REFERENCE_STEP = STEPS[0] / 32
GRID_STEP = STEPS[0]


def run_one(path: str, overrides: list) -> dict:
    """One run in a scratch folder: the displacement history and the energy-balance summary."""
    from cosim.master import run
    from cosim.results import read_results
    from cosim.scenario import load_scenario

    scenario = load_scenario(path, overrides + ["output.snapshot_times=[]"])
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "run.h5"
        start = time.perf_counter()
        summary = run(scenario, out, overwrite=True, progress=False)
        data = read_results(out)
    balance = summary.extras["energy_balance"]
    return {
        "overrides": overrides,
        "wall_time_s": time.perf_counter() - start,
        "time": data["interface/time"].tolist(),
        "displacement": data["interface/displacement"].tolist(),
        "balance_error": balance["relative_error"],
        "interface_energy_J": summary.interface_energy_J,
        "gross_wall_work_J": balance["scale_J"],
    }


def _pool(workers):
    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))


def sweep_seed(workers: int) -> dict:
    jobs = [(m, p, h) for m in MOTIONS for p in PREDICTORS for h in STEPS]
    overrides = [
        [
            f"coupling.wall_motion={m}",
            "coupling.strategy=serial_staggered",
            f"coupling.predictor={p}",
            f"coupling.step={h!r}",
        ]
        for m, p, h in jobs
    ]
    reference = [
        "coupling.wall_motion=hermite",
        "coupling.strategy=serial_staggered",
        "coupling.predictor=second_order",
        f"coupling.step={REFERENCE_STEP!r}",
    ]
    with _pool(workers) as pool:
        ref = pool.submit(run_one, str(SEED), reference)
        runs = list(pool.map(run_one, [str(SEED)] * len(jobs), overrides))
        ref = ref.result()
    from cosim.study.metrics import common_time_grid

    grid = common_time_grid(0.0, 0.03, GRID_STEP)
    q_ref = np.interp(grid, ref["time"], ref["displacement"])
    rows = []
    for (motion, predictor, step), r in zip(jobs, runs):
        e = np.interp(grid, r["time"], r["displacement"]) - q_ref
        rows.append(
            {
                "wall_motion": motion,
                "predictor": predictor,
                "step": step,
                "max_error_m": float(np.max(np.abs(e))),
                "rms_error_m": float(np.sqrt(np.mean(e**2))),
                "balance_error": r["balance_error"],
                "interface_energy_J": r["interface_energy_J"],
                "wall_time_s": r["wall_time_s"],
            }
        )
    return {"reference": {k: ref[k] for k in ("overrides", "balance_error", "wall_time_s")}, "rows": rows}


def sweep_stiff(workers: int) -> dict:
    jobs = [(m, n) for m in MOTIONS for n in (200, 800)]
    overrides = [[f"coupling.wall_motion={m}", f"fluid.n_particles={n}"] for m, n in jobs]
    with _pool(workers) as pool:
        runs = list(pool.map(run_one, [str(STIFF)] * len(jobs), overrides))
    return {
        "rows": [
            {
                "wall_motion": m,
                "n_particles": n,
                "balance_error": r["balance_error"],
                "gross_wall_work_J": r["gross_wall_work_J"],
                "wall_time_s": r["wall_time_s"],
            }
            for (m, n), r in zip(jobs, runs)
        ]
    }


def seed_table(result: dict) -> str:
    rows = result["rows"]
    lines = [
        "| predictor | wall_motion | "
        + " | ".join(f"H = {h:g} s" for h in STEPS)
        + " | observed orders (successive pairs) | energy balance error at each H |",
        "|---|---|" + "---|" * len(STEPS) + "---|---|",
    ]
    for predictor in PREDICTORS:
        for motion in MOTIONS:
            mine = sorted(
                (r for r in rows if r["predictor"] == predictor and r["wall_motion"] == motion),
                key=lambda r: -r["step"],
            )
            errors = [r["rms_error_m"] for r in mine]
            orders = ", ".join(
                f"{math.log(errors[k] / errors[k + 1]) / math.log(mine[k]['step'] / mine[k + 1]['step']):.2f}"
                for k in range(len(mine) - 1)
            )
            balance = ", ".join(f"{r['balance_error']:.1e}" for r in mine)
            lines.append(
                f"| {predictor} | {motion} | " + " | ".join(f"{e:.2e}" for e in errors) + f" | {orders} | {balance} |"
            )
    return "\n".join(lines)


def stiff_table(result: dict) -> str:
    lines = ["| wall_motion | particles | energy balance error | gross wall work [J] |", "|---|---|---|---|"]
    lines += [
        f"| {r['wall_motion']} | {r['n_particles']} | {r['balance_error']:.2e} | {r['gross_wall_work_J']:.4g} |"
        for r in result["rows"]
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=("seed", "stiff", "tables"))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    RESULTS.mkdir(parents=True, exist_ok=True)
    files = {"seed": RESULTS / "wall_motion_seed.json", "stiff": RESULTS / "wall_motion_stiff.json"}
    if args.what in files:
        start = time.perf_counter()
        result = sweep_seed(args.workers) if args.what == "seed" else sweep_stiff(args.workers)
        files[args.what].write_text(json.dumps(result, indent=1))
        print(f"{time.perf_counter() - start:.0f} s -> {files[args.what]}", file=sys.stderr)
    if files["seed"].exists() and args.what in ("seed", "tables"):
        print("RMS piston displacement error [m] against the reference:")
        print(seed_table(json.loads(files["seed"].read_text())), end="\n\n")
    if files["stiff"].exists() and args.what in ("stiff", "tables"):
        print(stiff_table(json.loads(files["stiff"].read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
