"""The seed scene exported as an SSP package and run by three masters: how far their piston
histories are apart.

Exports ``scenarios/seed_piston.yaml`` with ``coupling.strategy: parallel`` and no predictor (both
sides step from the values at t_n: what libcosim's fixed-step algorithm does) and no snapshots,
then runs the package with ``cosim run`` (cosim.api.simulate), libcosim
(tools/run_ssp_with_libcosim.py) and FMPy (tools/run_ssp_with_fmpy.py), and prints, per
quantity, the largest difference from cosim's history relative to its largest value, and the
force each master gave the structure over the first step.

    .venv/bin/python benchmarks/ssp/masters_agreement.py                  # 1.2 ms, 120 steps
    .venv/bin/python benchmarks/ssp/masters_agreement.py --end-time 0.03  # the seed's 30 ms
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT / "tools")]

import run_ssp_with_fmpy  # noqa: E402
import run_ssp_with_libcosim  # noqa: E402

from cosim.api import simulate  # noqa: E402
from cosim.plan import build_plan  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402
from cosim.ssp import export_plan  # noqa: E402

#: cosim's interface quantity -> the connector the other masters report
CONNECTORS = {
    "displacement": "structure.displacement",
    "velocity": "structure.velocity",
    "force": "structure.force",
    "pressure": "fluid.wall_pressure",
}
MASTERS = {"libcosim": run_ssp_with_libcosim.simulate, "FMPy master": run_ssp_with_fmpy.simulate}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--end-time", type=float, default=1.2e-3)
    args = parser.parse_args(argv)
    overrides = [
        "coupling.strategy=parallel",
        "coupling.predictor=none",
        f"end_time={args.end_time!r}",
        "output.snapshot_times=[]",
    ]
    scenario = load_scenario(ROOT / "scenarios" / "seed_piston.yaml", overrides)
    with tempfile.TemporaryDirectory() as folder:
        plan = build_plan(scenario)
        try:
            package = export_plan(plan, Path(folder) / "seed.ssp")
        finally:
            plan.close()
        histories, seconds = {}, {}
        t = time.perf_counter()
        results = simulate(package)
        seconds["cosim run"] = time.perf_counter() - t
        histories["cosim run"] = {q: results[f"interface/{q}"][1:] for q in CONNECTORS}
        for name, run in MASTERS.items():
            t = time.perf_counter()
            _, series = run(package)
            seconds[name] = time.perf_counter() - t
            histories[name] = {q: series[c] for q, c in CONNECTORS.items()}
    ours = histories["cosim run"]
    print(
        f"seed scene, parallel (Jacobi), H = {scenario.timing.H:g} s, {scenario.timing.n_steps} steps to "
        f"{scenario.timing.t1:g} s; largest |q| {np.max(np.abs(ours['displacement'])):.4g} m"
    )
    print(
        "| master | first-step force [N] | "
        + " | ".join(f"max diff {q} / max {q}" for q in CONNECTORS)
        + " | wall time [s] |"
    )
    print("|---" * (len(CONNECTORS) + 3) + "|")
    for name, history in histories.items():
        diffs = [np.max(np.abs(history[q] - ours[q])) / np.max(np.abs(ours[q])) for q in CONNECTORS]
        print(
            f"| {name} | {history['force'][0]:.6g} | "
            + " | ".join(f"{d:.1e}" for d in diffs)
            + f" | {seconds[name]:.2f} |"
        )


if __name__ == "__main__":
    main()
