"""Runs of a scenario whose piston histories the planar benchmarks compare (``planar_seed.py``,
``planar_obstacle.py``): run once, reused from their results file, refused when incomplete."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from cosim.api import load_results
from cosim.master import run
from cosim.scenario import load_scenario


def history(
    folder: Path, name: str, scenario: str, overrides: dict, wall_pressure: str | None = None
) -> tuple[np.ndarray, np.ndarray, str, float]:
    """(time, piston displacement, where it came from, the energy balance's largest error over
    the gas's gross work on the piston) of one run, run unless its complete results file exists;
    ``wall_pressure`` replaces the planar fluid's wall-load estimate (``PlanarConfig.wall_pressure``)."""
    path = folder / f"{name}.h5"
    if path.is_file() and load_results(path).attrs.get("complete"):
        results, origin = load_results(path), f"reused {path}"
    else:
        tic = time.perf_counter()
        resolved = load_scenario(scenario, [f"{key}={json.dumps(value)}" for key, value in overrides.items()])
        extra = None
        if wall_pressure is not None:
            config = dict(resolved.fluid.config(), wall_pressure=wall_pressure)
            extra = {"fluid": {"config": json.dumps(config, sort_keys=True)}}
        run(resolved, output=path, progress=False, extra_parameters=extra, overwrite=True)
        results = load_results(path)
        if not results.attrs.get("complete"):
            raise SystemExit(f"{name}: the run stopped: {results.attrs.get('reason')}")
        origin = f"ran in {time.perf_counter() - tic:.0f} s"
    balance = json.loads(results.attrs["summary"])["extras"]["energy_balance"]
    return (
        results.arrays["interface/time"],
        results.arrays["interface/displacement"],
        origin,
        balance["max_abs_error_J"] / balance["scale_J"],
    )
