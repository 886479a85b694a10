"""Stability study: which coupling strategy survives which hard case, and where explicit staggering fails.

Two sweeps, each written as JSON to ``studies/stability/results/`` and printed as the markdown
tables of ``docs/measurements/hard.md``:

``light``  the light piston (``scenarios/hard/light_piston.yaml``) over the added-mass ratio
           rho c A H / m (the mass m = rho c A H / ratio), every strategy of :data:`STRATEGIES`;
           then, for each explicit strategy, a bisection in log(ratio) between its largest stable
           and smallest unstable ratio: the stability limit.
``cases``  every hard case (``scenarios/hard/*.yaml``) with the strategies of :data:`CASE_STRATEGIES`.
``light2d``, ``cases2d``  the same in the plane (``fluid.dimension: 2``, :data:`PLANAR_ROWS` rows of
           particles across a periodic channel): the light piston over :data:`RATIOS_2D` with
           :data:`STRATEGIES_2D` (three bisection steps), and the light piston and the strong
           shock with :data:`CASE_STRATEGIES` — the rows of the 2D tables, short enough to run
           (~5 minutes on two workers).

A run is **stable** when it finishes and its energy balance (:mod:`cosim.energy_balance`) is
within the hard cases' tolerance (2 % of the gross work of the gas on the piston);
**inaccurate** when it finishes outside it; **stopped** when the divergence guard ends it (the
step is given); **failed** when something else ends it (an FMU error, or implicit sub-iterations
that do not converge).

Usage::

    python studies/stability/sweep.py light [--workers 2]
    python studies/stability/sweep.py cases [--workers 2]
    python studies/stability/sweep.py light2d [--workers 2]
    python studies/stability/sweep.py cases2d [--workers 2] [--case strong_shock]
    python studies/stability/sweep.py tables          # print the tables from the JSON files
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

ROOT = Path(__file__).resolve().parents[2]
HARD = ROOT / "scenarios" / "hard"
RESULTS = Path(__file__).resolve().parent / "results"
TOLERANCE = 0.02  # the hard cases' energy-balance tolerance (tests/hard/hard_support.py)
RHO_C_A_H = 1.0 * math.sqrt(1.4 * 1e5 / 1.0) * 0.01 * 1e-5  # kg, the light piston's gas and step

EXPLICIT = {
    "CSS, no predictor": ("coupling.strategy=serial_staggered", "coupling.predictor=none"),
    "CSS, 1st-order predictor": ("coupling.strategy=serial_staggered", "coupling.predictor=first_order"),
    "CSS, 2nd-order predictor": ("coupling.strategy=serial_staggered", "coupling.predictor=second_order"),
    "parallel, 2nd-order predictor": ("coupling.strategy=parallel", "coupling.predictor=second_order"),
}
IMPLICIT = {
    "implicit, none": ("coupling.strategy=implicit", "coupling.acceleration.name=none"),
    "implicit, constant 0.5": ("coupling.strategy=implicit", "coupling.acceleration={name: constant, omega: 0.5}"),
    "implicit, aitken": ("coupling.strategy=implicit", "coupling.acceleration.name=aitken"),
    "implicit, iqn-ils": ("coupling.strategy=implicit", "coupling.acceleration.name=iqn-ils"),
    "implicit, iqn-ils reuse 2": ("coupling.strategy=implicit", "coupling.acceleration={name: iqn-ils, reuse: 2}"),
}
STRATEGIES = {**EXPLICIT, **IMPLICIT}
CASE_STRATEGIES = ("CSS, no predictor", "CSS, 2nd-order predictor", "implicit, aitken", "implicit, iqn-ils")
RATIOS = (1e-3, 1e-2, 0.1, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 30.0)
CASES = ("light_piston", "strong_shock", "near_vacuum", "stiff_spring", "hard_compression", "long_run")
BISECTION_STEPS = 5
#: CFL sub-steps per coupling step (a sound run takes 2-10): without a cap, CSS with the first-order
#: predictor at ratio 2 runs for hours (its saturated oscillation slams the piston, the SPH step collapses)
MAX_SUBSTEPS = 1000
#: the 2D rows: rows of particles across the channel per case (the period must hold twice the
#: kernel support of the most expanded gas), the ratios, the light piston's strategies
PLANAR_ROWS = {"light_piston": 12, "strong_shock": 24}
#: the strong shock squeezes its gas 6 and then ~20 times along the channel: h >= 0.85 spacings
#: (h_factor 1.8, h >= 0.47 h0) keeps the squeezed rows of the lattice from buckling; Courant
#: 0.5: at 1 the planar fluid's own energy error (it has no conservative energy step) is 0.23
#: of the piston's gross work (docs/measurements/hard.md, "The 2D rows"); 24 rows hold the
#: support of its expanded gas
PLANAR_FLUID = {
    "light_piston": (),
    "strong_shock": (
        "fluid.h_factor=1.8",
        "fluid.effects.variable_smoothing_length={min_ratio: 0.47}",
        "fluid.courant=0.5",
    ),
}
RATIOS_2D = (0.1, 0.5, 1.0, 2.0, 5.0, 10.0)
STRATEGIES_2D = (*EXPLICIT, "implicit, aitken", "implicit, iqn-ils")
BISECTION_STEPS_2D = 3


def planar(case: str) -> tuple:
    """The overrides that run ``case`` in the plane."""
    return ("fluid.dimension=2", f"fluid.channel_rows={PLANAR_ROWS[case]}") + PLANAR_FLUID[case]


def _pool(workers: int) -> ProcessPoolExecutor:
    # spawn: every worker is a fresh interpreter that loads the FMUs itself
    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))


def run_one(case: str, label: str, overrides: tuple) -> dict:
    """One run in a scratch folder; its outcome, cost and energy figures as plain data."""
    from cosim.errors import DivergenceError
    from cosim.master import run
    from cosim.results import read_results
    from cosim.scenario import load_scenario

    # a CFL step collapsing below 1e-3 H is a failure to record, not hours of SPH steps
    scenario = load_scenario(
        HARD / f"{case}.yaml", list(overrides) + ["output.snapshot_times=[]", f"fluid.max_substeps={MAX_SUBSTEPS}"]
    )
    row = {"case": case, "strategy": label, "overrides": list(overrides)}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "run.h5"
        try:
            summary = run(scenario, out, overwrite=True, progress=False)
            row["outcome"] = "finished"
        except DivergenceError as exc:
            summary, row["outcome"], row["reason"] = None, "stopped", str(exc).split(".")[0]
        except Exception as exc:  # noqa: BLE001 - a study records every way a run ends
            summary, row["outcome"], row["reason"] = None, "failed", failure_reason(exc)
        res = read_results(out)
        row["wall_time_s"] = time.perf_counter() - start
        attrs = res["attrs"]
        row["steps_done"], row["steps_planned"] = int(attrs["steps_done"]), int(attrs["steps_planned"])
        from cosim.stability import initial_gas_energy

        row["interface_energy_of_E0"] = float(abs(res["energy/interface_energy"]).max()) / initial_gas_energy(scenario)
        if "strategy/iterations" in res:
            its = res["strategy/iterations"]
            row["iterations_mean"], row["iterations_max"] = float(its.mean()), int(its.max())
        report = json.loads(attrs["summary"])["extras"] if summary is None else summary.extras
        balance = report.get("energy_balance", {})
        if balance.get("scale_J", 0.0) > 0.0:
            scale = balance["scale_J"]
            terms = balance["contributors_max_abs_J"]
            row["balance_error"] = balance["relative_error"]
            row["coupling_error"] = (terms["interface_energy"] + terms["ambient_mismatch"]) / scale
            row["wall_work_mismatch"] = terms["wall_pressure_mismatch"] / scale
            row["fluid_integration"] = terms["fluid_time_integration"] / scale
            row["structure_integration"] = terms["structure_time_integration"] / scale
            row["gross_wall_work_J"] = scale
    row["verdict"] = verdict(row)
    print(
        f"{case:17s} {label:30s} {row.get('ratio_label', '')}{row['verdict']:24s} {row['wall_time_s']:6.1f} s",
        file=sys.stderr,
        flush=True,
    )
    return row


def failure_reason(exc: Exception) -> str:
    """The exception's first line, and an FMU's own error message where it logged one."""
    text = str(exc)
    reason = f"{type(exc).__name__}: {text.splitlines()[0][:160]}"
    logged = text.split("logStatusError: ", 1)
    return reason if len(logged) == 1 else f"{reason} | {logged[1].splitlines()[0][:300]}"


def verdict(row: dict) -> str:
    if row["outcome"] == "stopped":
        return f"stopped at step {row['steps_done']}"
    if row["outcome"] == "failed":
        return f"failed at step {row['steps_done']}"
    return "stable" if row.get("balance_error", math.inf) <= TOLERANCE else "inaccurate"


def light_overrides(label: str, ratio: float, plane: bool = False) -> tuple:
    mass = (f"structure.parameters.mass={RHO_C_A_H / ratio!r}",)
    return STRATEGIES[label] + mass + (planar("light_piston") if plane else ())


def sweep_light(workers: int, plane: bool = False) -> list[dict]:
    labels, ratios = (STRATEGIES_2D, RATIOS_2D) if plane else (tuple(STRATEGIES), RATIOS)
    jobs = [(label, ratio) for label in labels for ratio in ratios]
    with _pool(workers) as pool:
        rows = list(
            pool.map(
                run_one,
                ["light_piston"] * len(jobs),
                [label for label, _ in jobs],
                [light_overrides(label, ratio, plane) for label, ratio in jobs],
            )
        )
    for row, (_, ratio) in zip(rows, jobs):
        row["ratio"] = ratio
    rows += bisect_limits(rows, workers, plane)
    return rows


def bisect_limits(rows: list[dict], workers: int, plane: bool = False) -> list[dict]:
    """For each explicit strategy, refine between its largest stable and next ratio, in parallel."""
    brackets = {}
    for label in EXPLICIT:
        mine = sorted((r for r in rows if r["strategy"] == label), key=lambda r: r["ratio"])
        stable = [r["ratio"] for r in mine if r["verdict"] == "stable"]
        above = [r["ratio"] for r in mine if stable and r["ratio"] > stable[-1]]
        if stable and above:
            brackets[label] = [stable[-1], above[0]]
    refined = []
    with _pool(workers) as pool:
        for _ in range(BISECTION_STEPS_2D if plane else BISECTION_STEPS):
            labels = list(brackets)
            mids = [math.sqrt(brackets[label][0] * brackets[label][1]) for label in labels]
            found = pool.map(
                run_one,
                ["light_piston"] * len(labels),
                labels,
                [light_overrides(label, mid, plane) for label, mid in zip(labels, mids)],
            )
            for label, mid, row in zip(labels, mids, found):
                row["ratio"], row["bisection"] = mid, True
                refined.append(row)
                brackets[label][0 if row["verdict"] == "stable" else 1] = mid
    for label, (low, high) in brackets.items():
        refined.append({"strategy": label, "limit": [low, high]})
    return refined


def sweep_cases(workers: int, plane: bool = False, only: str | None = None) -> list[dict]:
    cases = tuple(PLANAR_ROWS) if plane else CASES
    cases = cases if only is None else (only,)
    jobs = [(case, label) for case in cases for label in CASE_STRATEGIES]
    overrides = [STRATEGIES[s] + (planar(c) if plane else ()) for c, s in jobs]
    with _pool(workers) as pool:
        return list(pool.map(run_one, [c for c, _ in jobs], [s for _, s in jobs], overrides))


def _cell(row: dict) -> str:
    text = row["verdict"]
    if "iterations_mean" in row and row["outcome"] == "finished":
        text += f", {row['iterations_mean']:.1f} it/step (max {row['iterations_max']})"
    if "balance_error" in row and row["outcome"] == "finished":
        text += f", E err {row['balance_error']:.1e}"
    return text


def light_tables(rows: list[dict]) -> str:
    grid = {(r["strategy"], r["ratio"]): r for r in rows if "ratio" in r and not r.get("bisection")}
    ratios = sorted({ratio for _, ratio in grid})
    labels = [label for label in STRATEGIES if any(key[0] == label for key in grid)]
    lines = ["| strategy | " + " | ".join(f"{x:g}" for x in ratios) + " |", "|---|" + "---|" * len(ratios)]
    for label in labels:
        cells = []
        for ratio in ratios:
            r = grid.get((label, ratio))
            cells.append("—" if r is None else _cell(r).replace("stopped at step", "stopped, step"))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    limits = [r for r in rows if "limit" in r]
    if limits:
        lines += ["", "| explicit strategy | stable up to rho c A H / m | unstable from |", "|---|---|---|"]
        lines += [f"| {r['strategy']} | {r['limit'][0]:.3g} | {r['limit'][1]:.3g} |" for r in limits]
    return "\n".join(lines)


def case_tables(rows: list[dict]) -> str:
    lines = ["| case | " + " | ".join(CASE_STRATEGIES) + " |", "|---|" + "---|" * len(CASE_STRATEGIES)]
    grid = {(r["case"], r["strategy"]): r for r in rows}
    for case in [c for c in CASES if any(key[0] == c for key in grid)]:
        cells = [_cell(grid[(case, label)]) if (case, label) in grid else "—" for label in CASE_STRATEGIES]
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def term_table(rows: list[dict]) -> str:
    """The energy balance of every finished hard-case run, term by term, over the gross wall work."""
    lines = [
        "| case | strategy | gross wall work [J] | balance error | fluid time integration | wall-work mismatch "
        "| coupling (interface + ambient) | structure time integration |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["outcome"] == "finished" and "balance_error" in r:
            lines.append(
                f"| {r['case']} | {r['strategy']} | {r['gross_wall_work_J']:.4g} | {r['balance_error']:.1e} | "
                f"{r['fluid_integration']:.1e} | {r['wall_work_mismatch']:.1e} | {r['coupling_error']:.1e} | "
                f"{r['structure_integration']:.1e} |"
            )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=("light", "cases", "light2d", "cases2d", "tables"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--case", choices=CASES, help="cases, cases2d: run this case only (the others' rows are kept)")
    args = parser.parse_args(argv)
    RESULTS.mkdir(parents=True, exist_ok=True)
    files = {
        "light": RESULTS / "light_piston.json",
        "cases": RESULTS / "hard_cases.json",
        "light2d": RESULTS / "light_piston_2d.json",
        "cases2d": RESULTS / "hard_cases_2d.json",
    }
    if args.what in files:
        start = time.perf_counter()
        plane = args.what.endswith("2d")
        if args.what.startswith("light"):
            rows = sweep_light(args.workers, plane)
        else:
            rows = sweep_cases(args.workers, plane, args.case)
            if args.case is not None and files[args.what].exists():
                kept = [r for r in json.loads(files[args.what].read_text()) if r["case"] != args.case]
                rows = kept + rows
        files[args.what].write_text(json.dumps(rows, indent=1))
        print(f"{len(rows)} rows in {time.perf_counter() - start:.0f} s -> {files[args.what]}", file=sys.stderr)
    for name in files:
        if files[name].exists() and args.what in (name, "tables"):
            rows = json.loads(files[name].read_text())
            if name.startswith("light"):
                print(light_tables(rows), end="\n\n")
            else:
                print(case_tables(rows), end="\n\n")
                print(term_table(rows), end="\n\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
