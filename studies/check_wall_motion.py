"""Is the fluid's wall path inside a coupling step what limits the second-order schemes?

CSS with the second-order predictor on the seed case, with the fluid FMU's ``wall_motion``
parameter ``linear`` (its default: the wall moves linearly between the communicated states) and
``hermite`` (the cubic through both positions and velocities). That parameter is not a scenario
key, so this goes through ``cosim.master.run(extra_parameters=...)`` instead of a study. Errors
are against the reference run of ``studies/coupling_over_H.yaml``, read from the run cache, on
that study's common time grid; run that study first.

    .venv/bin/python studies/check_wall_motion.py [STUDIES_RESULTS_FOLDER]
"""

from __future__ import annotations

import csv
import sys
import tempfile
from pathlib import Path

import numpy as np

from cosim.master import run
from cosim.results import read_results
from cosim.scenario import load_scenario
from cosim.study.metrics import common_time_grid

HERE = Path(__file__).resolve().parent


def main(results=HERE / "results"):
    results = Path(results)
    table = results / "coupling_over_H" / "coupling_over_H.csv"
    with table.open() as f:
        key = next(row["key"] for row in csv.DictReader(f) if row["role"] == "reference")
    reference = read_results(results / "cache" / key / "results.h5")
    grid = common_time_grid(0.0, 0.03, 1.2e-4)
    q_ref = np.interp(grid, reference["interface/time"], reference["interface/displacement"])
    out = Path(tempfile.mkdtemp(prefix="wall-motion-")) / "run.h5"
    print("| wall_motion | H [s] | max abs(q - q_ref) [m] | RMS [m] |\n|---|---|---|---|")
    for motion in ("linear", "hermite"):
        for step in (6e-5, 3e-5, 1.5e-5, 7.5e-6):
            scenario = load_scenario(
                HERE.parent / "scenarios" / "seed_piston.yaml",
                [f"coupling.step={step}", "coupling.predictor=second_order"],
            )
            run(scenario, out, overwrite=True, progress=False, extra_parameters={"fluid": {"wall_motion": motion}})
            data = read_results(out)
            e = np.interp(grid, data["interface/time"], data["interface/displacement"]) - q_ref
            print(f"| {motion} | {step:g} | {np.max(np.abs(e)):.3e} | {np.sqrt(np.mean(e**2)):.3e} |", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
