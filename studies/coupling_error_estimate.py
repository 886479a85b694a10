"""Validation of the coupling error estimate: the estimate of every run against its error measured
against a fine reference run.

For each case (the seed scenario and hard cases from ``scenarios/``), every strategy of
:data:`STRATEGIES` that the case runs stably, at every coupling step of :data:`STEPS`, is run once;
the case's reference is the same scene with implicit coupling at :data:`REFERENCE_STEP`, and
every run's structure FMU steps at most :data:`REFERENCE_STEP` inside a coupling step. A run's
measured coupling error is the largest difference of its piston displacement (and of the force on
the piston) from the reference's, on the run's own communication points; its estimate is the
``max_displacement_m`` (``max_force_N``) of its ``/coupling_error`` totals. The floor of a case at
a step is how far one run of it moves when the fluid's CFL number is halved (:data:`FLOOR_COURANT`):
the fluid's own time integration, which no coupling estimate is meant to see; a run whose measured
error is below :data:`ABOVE_FLOOR` times the floor is marked as at the floor. Every run's histories
go to ``studies/coupling_error/results.json`` (several MB, not kept in git), its figures to
``errors.json`` beside it, the scatter plot to ``docs/figures/coupling_error_estimate.png`` and the
tables to standard output (the markdown of ``docs/explanation/coupling_error.md``).

``variants`` runs one case (the strong shock) again with the plan mapping fewer of the fluid's
optional outputs the estimate reads (:data:`cosim.coupling_error.FLUID_OUTPUTS_READ`), as for a
fluid FMU that has only those, and prints the ranges of the ratios for each subset.

Usage::

    python studies/coupling_error_estimate.py run [--workers 2] [--resume]
    python studies/coupling_error_estimate.py report          # tables and plot from the JSON
    python studies/coupling_error_estimate.py variants [--workers 2]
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

ROOT = Path(__file__).resolve().parents[1]
RESULTS = (
    Path(__file__).resolve().parent / "coupling_error" / "results.json"
)  #: every run's histories (not kept in git)
ERRORS = RESULTS.with_name("errors.json")  #: the figures of every run: estimates, measured errors, floors
FIGURE = ROOT / "docs" / "figures" / "coupling_error_estimate.png"

SUBCYCLED = (
    "coupling.strategy=subcycled",
    "coupling.predictor=second_order",
    "coupling.fluid_substeps=2",
    "coupling.structure_substeps=2",
)
STRATEGIES = {
    "CSS, no predictor": ("coupling.strategy=serial_staggered", "coupling.predictor=none"),
    "CSS, 2nd-order predictor": ("coupling.strategy=serial_staggered", "coupling.predictor=second_order"),
    "parallel, 2nd-order predictor": ("coupling.strategy=parallel", "coupling.predictor=second_order"),
    "sub-cycled 2/2, 2nd-order predictor": SUBCYCLED,
    "implicit, iqn-ils": ("coupling.strategy=implicit", "coupling.predictor=second_order"),
}
#: case -> (scenario file, overrides of every run, the strategies it runs stably at these steps)
CASES = {
    "seed_piston": ("scenarios/seed_piston.yaml", ("end_time=0.01",), tuple(STRATEGIES)),
    "strong_shock": ("scenarios/hard/strong_shock.yaml", (), tuple(STRATEGIES)),
    "hard_compression": (
        "scenarios/hard/hard_compression.yaml",
        ("end_time=6.0e-3",),
        ("CSS, 2nd-order predictor", "implicit, iqn-ils"),
    ),
    "light_piston": ("scenarios/hard/light_piston.yaml", (), ("implicit, iqn-ils",)),
}
#: a case's own coupling steps, where those of STEPS do not suit it (the light piston's implicit
#: iterations do not converge at rho c A H / m = 20 and 40: H = 2e-5 and 4e-5 s)
CASE_STEPS = {"light_piston": (2.5e-6, 5.0e-6, 1.0e-5)}
STEPS = (1.0e-5, 2.0e-5, 4.0e-5)
REFERENCE_STEP = 1.25e-6
#: every run's structure takes the reference's step inside each coupling step: its own time
#: integration error is then the same in every run and the reference, and the measured error the
#: coupling's (the builtin FMU's default sub-step is 1e-5 s, whose HHT error would be measured too)
SAME_SOLVER_STEPS = (f"structure.parameters.max_step={REFERENCE_STEP!r}",)
REFERENCE = ("coupling.strategy=implicit", "coupling.predictor=first_order")
#: each case's floor at each coupling step: the strategy of FLOOR_STRATEGY again with the fluid's
#: CFL number halved. How far that moves the piston is the fluid's own time integration error at
#: that step, which no coupling estimate is meant to see and below which no coupling error is
#: measurable against the reference
FLOOR_COURANT = "fluid.courant=0.15"
FLOOR_STRATEGY = {"light_piston": "implicit, iqn-ils"}  # the others: CSS with the 2nd-order predictor
#: a run's coupling error is measurable when its measured error is at least this times the floor
ABOVE_FLOOR = 2.0


def run_one(case: str, label: str, overrides: tuple, fluid_outputs: tuple | None = None) -> dict:
    """One run in a scratch folder: its outcome, its interface history and its estimate;
    ``fluid_outputs``: the optional fluid outputs the plan maps (None: every one the FMU has)."""
    from cosim.master import run
    from cosim.plan import build
    from cosim.results import read_results
    from cosim.scenario import load_scenario

    if fluid_outputs is not None:  # this worker process's plans map only these
        build.OPTIONAL_FLUID_OUTPUTS = tuple(fluid_outputs)

    path, fixed, _ = CASES[case]
    scenario = load_scenario(
        ROOT / path, list(fixed) + list(SAME_SOLVER_STEPS) + list(overrides) + ["output.snapshot_times=[]"]
    )
    row = {"case": case, "strategy": label, "overrides": list(overrides), "H": scenario.timing.H}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "run.h5"
        try:
            summary = run(scenario, out, overwrite=True, progress=False)
            row["outcome"] = "finished"
            row["estimate"] = summary.extras["coupling_error"]
        except Exception as exc:  # noqa: BLE001 - a study records every way a run ends
            row["outcome"], row["reason"] = "failed", f"{type(exc).__name__}: {str(exc)[:200]}"
        res = read_results(out)
    row["cpu_wall_s"] = time.perf_counter() - start
    for key in ("time", "displacement", "force"):
        row[key] = res[f"interface/{key}"].tolist()
    for key in ("displacement", "force"):
        if f"coupling_error/{key}" in res:
            row[f"estimated_{key}"] = res[f"coupling_error/{key}"].tolist()
    print(
        f"{case:17s} {label:36s} H = {row['H']:.3g} s: {row['outcome']} in {row['cpu_wall_s']:.1f} s",
        file=sys.stderr,
        flush=True,
    )
    return row


def jobs() -> list[tuple]:
    out = []
    for case, (_, _, labels) in CASES.items():
        out.append((case, "reference", REFERENCE + (f"coupling.step={REFERENCE_STEP!r}",)))
        floor = FLOOR_STRATEGY.get(case, "CSS, 2nd-order predictor")
        out += [
            (case, f"floor: {floor}", STRATEGIES[floor] + (f"coupling.step={H!r}", FLOOR_COURANT))
            for H in CASE_STEPS.get(case, STEPS)
        ]
        out += [
            (case, label, STRATEGIES[label] + (f"coupling.step={H!r}",))
            for label in labels
            for H in CASE_STEPS.get(case, STEPS)
        ]
    return out


#: the case of ``variants`` and the subsets of the fluid's optional outputs it maps
VARIANT_CASE = "strong_shock"
VARIANTS = {
    "neither": (),
    "mean_wall_pressure only": ("mean_wall_pressure",),
    "mean_wall_pressure and wall_density": ("mean_wall_pressure", "wall_density"),
}
FIRST_ORDER = ("CSS, no predictor", "parallel, 2nd-order predictor")


def variants(workers: int) -> None:
    """The ranges of the estimate's ratios on :data:`VARIANT_CASE` for each of :data:`VARIANTS`."""
    case_jobs = [job for job in jobs() if job[0] == VARIANT_CASE and not job[1].startswith("floor")]
    print(
        "| the fluid's outputs the estimate reads | first-order runs | second-order runs "
        "| force, every strategy but parallel |"
    )
    print("|---|---|---|---|")
    for name, outputs in VARIANTS.items():
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            rows = list(pool.map(run_one, *zip(*case_jobs), [outputs] * len(case_jobs)))
        errors = measured_errors(rows)

        def span(values):
            return f"{min(values):.2g}–{max(values):.3g} ({len(values)})"

        first = [e["ratio_displacement"] for e in errors if e["strategy"] in FIRST_ORDER]
        second = [e["ratio_displacement"] for e in errors if e["strategy"] not in FIRST_ORDER]
        force = [e["ratio_force"] for e in errors if not e["strategy"].startswith("parallel")]
        print(f"| {name} | {span(first)} | {span(second)} | {span(force)} |")


def run_all(workers: int, keep: list[dict]) -> list[dict]:
    """Every job not among the rows ``keep`` (an earlier run's, to resume it), and those rows."""
    done = {(row["case"], row["strategy"], tuple(row["overrides"])): row for row in keep}
    todo = [job for job in jobs() if (job[0], job[1], tuple(job[2])) not in done]
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        rows = list(pool.map(run_one, *zip(*todo))) if todo else []
    wanted = {(case, label, tuple(overrides)) for case, label, overrides in jobs()}
    return [row for key, row in done.items() if key in wanted] + rows


def _difference(row: dict, ref: dict, key: str) -> np.ndarray:
    return np.asarray(row[key]) - np.interp(row["time"], ref["time"], ref[key])


def measured_errors(rows: list[dict]) -> list[dict]:
    """Each finished run's measured displacement and force errors against its case's reference
    (largest and root-mean-square over the run's communication points), beside its estimates and
    its case's floor."""
    finished = [row for row in rows if row["outcome"] == "finished"]
    refs = {row["case"]: row for row in finished if row["strategy"] == "reference"}
    runs = {(row["case"], row["strategy"], row["H"]): row for row in finished}
    floors = {}  # (case, H) -> how far halving the fluid's CFL number moves that run
    for (case, label, H), row in runs.items():
        if label.startswith("floor: ") and (case, label[len("floor: ") :], H) in runs:
            floors[case, H] = row, runs[case, label[len("floor: ") :], H]
    out = []
    for row in finished:
        if row["strategy"] == "reference" or row["strategy"].startswith("floor") or row["case"] not in refs:
            continue
        ref, estimate = refs[row["case"]], row["estimate"]
        if "max_displacement_m" not in estimate:
            continue
        entry = {
            "case": row["case"],
            "strategy": row["strategy"],
            "H": row["H"],
            "cpu_wall_s": row["cpu_wall_s"],
            "max_abs_displacement": float(np.max(np.abs(row["displacement"]))),
        }
        for key in ("displacement", "force"):
            measured = _difference(row, ref, key)
            estimated = np.asarray(row[f"estimated_{key}"])
            pair = floors.get((row["case"], row["H"]))
            floor = _difference(pair[0], pair[1], key) if pair is not None else None
            entry[f"estimated_{key}"] = float(np.max(np.abs(estimated)))
            entry[f"measured_{key}"] = float(np.max(np.abs(measured)))
            entry[f"ratio_{key}"] = entry[f"estimated_{key}"] / entry[f"measured_{key}"]
            entry[f"rms_ratio_{key}"] = float(np.sqrt(np.mean(estimated**2) / np.mean(measured**2)))
            entry[f"floor_{key}"] = float(np.max(np.abs(floor))) if floor is not None else math.nan
            entry[f"measurable_{key}"] = bool(entry[f"measured_{key}"] >= ABOVE_FLOOR * entry[f"floor_{key}"])
        out.append(entry)
    return out


def _distribution(errors: list[dict], key: str, measurable_only: bool) -> str:
    ratios = np.array([e[key] for e in errors if e[f"measurable_{key.rsplit('_', 1)[1]}"] or not measurable_only])
    if not ratios.size:
        return "no runs"
    inside = np.mean((ratios >= 1 / 3) & (ratios <= 3))
    return (
        f"{ratios.size} runs: min {ratios.min():.3g}, median {np.median(ratios):.3g}, max {ratios.max():.3g}; "
        f"within a factor 3: {inside:.0%}"
    )


def report(rows: list[dict]) -> None:
    errors = measured_errors(rows)
    ERRORS.write_text(json.dumps(errors, indent=1))
    print(
        "| case | strategy | H [s] | estimated max displacement error [m] | measured [m] | ratio | "
        "estimated max force error [N] | measured [N] | ratio | ratio of RMS force |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for e in errors:
        mark = {key: "" if e[f"measurable_{key}"] else " (floor)" for key in ("displacement", "force")}
        print(
            f"| {e['case']} | {e['strategy']} | {e['H']:.3g} | {e['estimated_displacement']:.3g} | "
            f"{e['measured_displacement']:.3g}{mark['displacement']} | {e['ratio_displacement']:.2f} | "
            f"{e['estimated_force']:.3g} | {e['measured_force']:.3g}{mark['force']} | {e['ratio_force']:.2f} | "
            f"{e['rms_ratio_force']:.2f} |"
        )
    print("\n| case | H [s] | floor: displacement [m] | floor: force [N] |")
    print("|---|---|---|---|")
    shown = set()
    for e in errors:
        if (e["case"], e["H"]) not in shown:
            shown.add((e["case"], e["H"]))
            print(f"| {e['case']} | {e['H']:.3g} | {e['floor_displacement']:.3g} | {e['floor_force']:.3g} |")
    print()
    for key in ("ratio_displacement", "ratio_force", "rms_ratio_force"):
        print(f"- {key}, every run: {_distribution(errors, key, False)}")
        print(f"- {key}, runs above {ABOVE_FLOOR:g} x the floor: {_distribution(errors, key, True)}")
    for row in rows:
        if row["outcome"] != "finished":
            print(f"\nnot finished: {row['case']} {row['strategy']} H = {row['H']:.3g}: {row.get('reason', '')}")
    plot(errors)


def plot(errors: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    markers = dict(zip(STRATEGIES, "osD^v"))
    colours = dict(zip(CASES, ("C0", "C1", "C2", "C3")))
    for ax, name, unit in zip(axes, ("displacement", "force"), ("m", "N")):
        values = [(e[f"measured_{name}"], e[f"estimated_{name}"]) for e in errors]
        for e, (x, y) in zip(errors, values):
            measurable = e[f"measurable_{name}"]
            ax.loglog(
                x, y, markers[e["strategy"]], color=colours[e["case"]], mfc=colours[e["case"]] if measurable else "none"
            )
            ax.annotate(f"{e['H'] * 1e6:.0f}", (x, y), textcoords="offset points", xytext=(4, 2), fontsize=6)
        low = min(min(v) for v in values) / 2
        high = max(max(v) for v in values) * 2
        line = np.array([low, high])
        ax.loglog(line, line, "k-", lw=0.8, label="estimate = measured")
        ax.loglog(line, 3 * line, "k:", lw=0.8, label="factor 3")
        ax.loglog(line, line / 3, "k:", lw=0.8)
        ax.set_xlabel(f"measured largest {name} error against the reference [{unit}]")
        ax.set_ylabel(f"estimated largest {name} error [{unit}]")
        ax.set_title(f"Coupling error estimate of the piston {name}")
    handles = [plt.Line2D([], [], ls="", marker=markers[s], color="k", mfc="none", label=s) for s in STRATEGIES]
    handles += [plt.Line2D([], [], ls="", marker="s", color=c, label=case) for case, c in colours.items()]
    axes[0].legend(handles=handles + axes[0].get_legend_handles_labels()[0][:2], fontsize=7, loc="upper left")
    fig.text(
        0.5,
        0.01,
        f"labels: coupling step H in microseconds; filled: measured error above {ABOVE_FLOOR:g} x the "
        "floor (the fluid's own time integration), hollow: at the floor",
        ha="center",
        fontsize=8,
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=130)
    print(f"\nplot: {FIGURE.relative_to(ROOT)}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("run", "report", "variants"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--resume",
        action="store_true",
        help="keep the runs of the results file that are still wanted, make only the others",
    )
    args = parser.parse_args(argv)
    if args.what == "variants":
        variants(args.workers)
        return
    if args.what == "run":
        rows = run_all(args.workers, json.loads(RESULTS.read_text()) if args.resume and RESULTS.exists() else [])
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(rows))
    report(json.loads(RESULTS.read_text()))


if __name__ == "__main__":
    main()
