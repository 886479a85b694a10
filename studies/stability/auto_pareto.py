"""Does ``coupling.strategy: auto`` choose well? The light-piston sweep with every strategy and auto.

For each added-mass ratio rho c A H / m of :data:`sweep.RATIOS` (1e-3 to 30) the light piston
(``scenarios/hard/light_piston.yaml``, m = rho c A H / ratio) runs with every strategy of
:data:`sweep.STRATEGIES`, with ``coupling.strategy: auto``, and once as the reference: implicit
IQN-ILS at the same step, converged to ``rtol = 1e-10``, the coupled problem's solution at this H.
Each run's **error** is max |q - q_ref| over the run divided by max |q_ref|: the coupling's own
error, as every run shares the reference's fluid and structure discretisation. Its **cost** is
the fluid FMU's doStep calls (deterministic: the fluid is the expensive side) and its CPU time
(two runs share the two cores, so their wall times distort each other; each worker makes a
two-step run first, so imports and compiled kernels load outside the timings). A run is **stable** as in
:func:`sweep.verdict` (finished, energy balance within 2 % of the gross wall work).

Checked for every ratio: the auto run is stable, and no other run of the ratio dominates it (cost
<= and error <=, one strictly) — by doStep calls, and separately by CPU time (leaving out the
run of the configuration auto chose: the same run, its CPU time differing by noise only).

Usage::

    python studies/stability/auto_pareto.py [--workers 2]     # runs, writes results/auto_pareto.json
    python studies/stability/auto_pareto.py --tables           # the table from the JSON file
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep  # noqa: E402 - the sibling script's strategies, ratios and verdict

AUTO = "auto"
AUTO_OVERRIDES = ("coupling={mode: two_way, strategy: auto, step: 1.0e-5}",)
REFERENCE = "reference"
REFERENCE_OVERRIDES = (
    "coupling.strategy=implicit",
    "coupling.acceleration.name=iqn-ils",
    "coupling.rtol=1e-10",
    "coupling.max_iterations=100",
    "coupling.on_max_iterations=accept",
)
RESULTS = sweep.RESULTS / "auto_pareto.json"


def run_one(label: str, ratio: float) -> dict:
    """One light-piston run at ``ratio``; its verdict, costs and displacement history."""
    from cosim.errors import CosimError, DivergenceError
    from cosim.master import run
    from cosim.results import read_results
    from cosim.scenario import load_scenario

    strategy = {AUTO: AUTO_OVERRIDES, REFERENCE: REFERENCE_OVERRIDES}.get(label) or sweep.STRATEGIES[label]
    overrides = list(strategy) + [
        f"structure.parameters.mass={sweep.RHO_C_A_H / ratio!r}",
        "output.snapshot_times=[]",
        f"fluid.max_substeps={sweep.MAX_SUBSTEPS}",
    ]
    row = {"strategy": label, "ratio": ratio, "overrides": overrides}
    cpu, wall = time.process_time(), time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "run.h5"
        try:
            summary = run(
                load_scenario(sweep.HARD / "light_piston.yaml", overrides), out, overwrite=True, progress=False
            )
            row["outcome"] = "finished"
        except DivergenceError as exc:
            summary, row["outcome"], row["reason"] = None, "stopped", str(exc)[:200]
        except CosimError as exc:
            summary, row["outcome"], row["reason"] = None, "failed", str(exc)[:200]
        row["cpu_time_s"], row["wall_time_s"] = time.process_time() - cpu, time.perf_counter() - wall
        res = read_results(out)
        attrs = res["attrs"]
        row["steps_done"] = int(attrs["steps_done"])
        report = json.loads(attrs["summary"]) if summary is None else summary.__dict__
        row["fluid_do_steps"] = int(report["fmu_calls"]["fluid"].get("fmi2DoStep", 0))
        row["strategy_run"] = report["strategy"]
        if "strategy_choice" in attrs:
            choice = json.loads(attrs["strategy_choice"])
            row["chose"] = choice["label"]
        balance = report["extras"].get("energy_balance", {})
        if balance.get("scale_J", 0.0) > 0.0:
            row["balance_error"] = balance["relative_error"]
        row["displacement"] = [float(q) for q in res["interface/displacement"]]
    row["verdict"] = sweep.verdict(row)
    print(f"{label:30s} {ratio:8.3g} {row['verdict']:22s} {row['cpu_time_s']:6.1f} s CPU", file=sys.stderr, flush=True)
    return row


def warm_up():
    """A two-step run in each worker first: its imports and compiled kernels load outside the timings."""
    from cosim.master import run
    from cosim.scenario import load_scenario

    with tempfile.TemporaryDirectory() as scratch:
        run(
            load_scenario(sweep.HARD / "light_piston.yaml", ["end_time=2e-5", "output.snapshot_times=[]"]),
            Path(scratch) / "warm.h5",
            progress=False,
        )


def run_all(workers: int) -> list[dict]:
    labels = list(sweep.STRATEGIES) + [AUTO, REFERENCE]
    jobs = [(label, ratio) for ratio in sweep.RATIOS for label in labels]
    context = multiprocessing.get_context("spawn")  # fresh interpreters that load the FMUs themselves
    with ProcessPoolExecutor(workers, mp_context=context, initializer=warm_up) as pool:
        return list(pool.map(run_one, [label for label, _ in jobs], [ratio for _, ratio in jobs]))


#: errors below this are the implicit runs' own convergence tolerance (``coupling.rtol`` 1e-8), not
#: a difference in accuracy: two runs under it are equally accurate
ERROR_FLOOR = 1e-8


def dominated_by(row: dict, others: list[dict], cost: str) -> list[str]:
    """The runs among ``others`` with cost <= and error <= than ``row``'s, one of them strictly
    (errors compared above :data:`ERROR_FLOOR`)."""

    def error(r):
        return max(r["error"], ERROR_FLOOR)

    return [
        o["strategy"]
        for o in others
        if o[cost] <= row[cost] and error(o) <= error(row) and (o[cost] < row[cost] or error(o) < error(row))
    ]


def analyse(rows: list[dict]) -> list[dict]:
    """Per ratio: every run's error against the reference; the auto run's verdict and dominators."""
    out = []
    for ratio in sweep.RATIOS:
        mine = {r["strategy"]: r for r in rows if r["ratio"] == ratio}
        q_ref = np.asarray(mine[REFERENCE]["displacement"])
        scale = float(np.max(np.abs(q_ref)))
        for r in mine.values():
            q = np.asarray(r["displacement"])
            usable = r["outcome"] == "finished" and q.shape == q_ref.shape and np.all(np.isfinite(q))
            r["error"] = float(np.max(np.abs(q - q_ref))) / scale if usable else math.inf
        auto = mine[AUTO]
        others = [r for label, r in mine.items() if label not in (AUTO, REFERENCE) and math.isfinite(r["error"])]
        # the run of the configuration auto chose is auto's twin: same error, its CPU time differs by noise only
        different = [r for r in others if r["strategy"] != auto.get("chose")]
        out.append(
            {
                "ratio": ratio,
                "auto": auto,
                "others": others,
                "dominated_by_calls": dominated_by(auto, others, "fluid_do_steps"),
                "dominated_by_cpu": dominated_by(auto, different, "cpu_time_s"),
            }
        )
    return out


def _dominators(labels, mine) -> str:
    return (
        ", ".join(
            f"{label} ({mine[label]['cpu_time_s']:.2f} s, {mine[label]['fluid_do_steps']} doSteps, error "
            f"{mine[label]['error']:.1e})"
            for label in labels
        )
        or "none"
    )


def table(rows: list[dict]) -> str:
    lines = [
        "| rho c A H / m | auto chose | verdict | error | fluid doSteps | CPU [s] | dominated by (doSteps) "
        "| dominated by another configuration (CPU time) | most accurate explicit run (error) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for item in analyse(rows):
        auto = item["auto"]
        mine = {r["strategy"]: r for r in item["others"]}
        explicit = [r for r in item["others"] if r["strategy"] in sweep.EXPLICIT]
        best = min(explicit, key=lambda r: r["error"], default=None)
        best_text = f"{best['strategy']} ({best['error']:.2e})" if best else "none finished"
        lines.append(
            f"| {item['ratio']:g} | {auto.get('chose', '?')} | {auto['verdict']} | {auto['error']:.2e} | "
            f"{auto['fluid_do_steps']} | {auto['cpu_time_s']:.2f} | "
            f"{_dominators(item['dominated_by_calls'], mine)} | {_dominators(item['dominated_by_cpu'], mine)} "
            f"| {best_text} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--tables", action="store_true", help="only print the table from the JSON file")
    args = parser.parse_args(argv)
    if not args.tables:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        rows = run_all(args.workers)
        RESULTS.write_text(json.dumps(rows))
        print(f"{len(rows)} runs in {time.perf_counter() - start:.0f} s -> {RESULTS}", file=sys.stderr)
    rows = json.loads(RESULTS.read_text())
    print(table(rows))
    items = analyse(rows)
    bad = [i["ratio"] for i in items if i["auto"]["verdict"] != "stable" or i["dominated_by_calls"]]
    print(
        f"\nauto stable and not dominated (by doSteps) at {len(items) - len(bad)} of {len(items)} ratios"
        + (f"; not at {bad}" if bad else "")
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
