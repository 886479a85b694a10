"""PySPH 1.0b2's Sod example as a peer: one run, and the search for its largest accurate time step.

The peer runs ``pysph.examples.gas_dynamics.sod_shocktube`` (its default ADKE scheme, t = 0.15) in
its own virtual environment; install it with

    python3 -m venv /tmp/pysph-venv
    /tmp/pysph-venv/bin/pip install cython mako numpy setuptools wheel cyarray compyle beaker pytools
    /tmp/pysph-venv/bin/pip install --no-build-isolation pysph      # builds from source, ~3 min

The example keeps dt = 1e-4 at every resolution, but it runs stably at larger steps, so a fair
comparison tunes its step too: :func:`tuned_step` finds the largest step whose L1(rho) stays
within ``tolerance`` (10 %) of the default step's, by a geometric ladder (x1.25 per rung) up to
the first rung that fails (diverges or loses accuracy), then two bisections between the last
good rung and that one.  PySPH lands its last step exactly on t = 0.15 whatever dt.  Errors are
computed here by ``fluid.verification.l1_error`` against ``fluid.riemann``, as ours.
"""

from __future__ import annotations

import json
import math
import re
import resource
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from fluid.riemann import solve_riemann
from fluid.verification import l1_error

SOD_TIME = 0.15
DEFAULT_STEP = 1e-4
EXACT = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)
PEER_SIZES = {396: 352, 3204: 2848}  # total particles -> PySPH's --nl (left particles)
LOADER = """
import json, sys
from pysph.solver.utils import load
data = load(sys.argv[1])
fluid = data["arrays"]["fluid"]
print(json.dumps({"x": fluid.x.tolist(), "rho": fluid.rho.tolist(), "h": fluid.h.tolist(),
                  "t": data["solver_data"]["t"], "count": data["solver_data"]["count"]}))
"""


def children_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_process(python: str, n: int, out: str, *extra: str):
    """One PySPH process: ``(completed process, wall s, CPU s)``."""
    cpu, start = children_cpu_seconds(), time.perf_counter()
    run = subprocess.run(
        [
            python,
            "-m",
            "pysph.examples.gas_dynamics.sod_shocktube",
            "--nl",
            str(PEER_SIZES[n]),
            "-d",
            out,
            "--pfreq",
            "100000",
            *extra,
        ],
        capture_output=True,
        text=True,
    )
    return run, time.perf_counter() - start, children_cpu_seconds() - cpu


def peer_sod(python: str, n: int, step: float = DEFAULT_STEP, startup: bool = True) -> dict:
    """PySPH's Sod at ``step``: solve time ("Run took"), process wall and CPU time (less that of a
    one-step run, i.e. without import and set-up, when ``startup``), steps, L1(rho); ``{"diverged":
    True, ...}`` if it failed or its density is not finite."""
    with tempfile.TemporaryDirectory() as out:
        run, wall, cpu = run_process(python, n, out, "--timestep", repr(step))
        outputs = sorted(Path(out).glob("sod_shocktube_*.npz"))
        if run.returncode != 0 or not outputs:
            return {"n": n, "step": step, "diverged": True, "l1_rho": math.inf}
        solve = float(re.search(r"Run took: ([0-9.]+) secs", run.stdout).group(1))
        loaded = json.loads(
            subprocess.run([python, "-c", LOADER, str(outputs[-1])], capture_output=True, text=True, check=True).stdout
        )
    x, rho = np.array(loaded["x"]), np.array(loaded["rho"])
    if abs(loaded["t"] - SOD_TIME) > 1e-9 or not np.all(np.isfinite(rho)):
        return {"n": n, "step": step, "diverged": True, "l1_rho": math.inf}
    startup_cpu = 0.0
    if startup:
        with tempfile.TemporaryDirectory() as out:  # import and set-up alone: one step
            _, _, startup_cpu = run_process(python, n, out, "--tf", repr(step), "--timestep", repr(step))
    return {
        "n": x.size,
        "step": step,
        "diverged": False,
        "seconds": solve,
        "process_seconds": wall,
        "steps": loaded["count"],
        "cpu_seconds": cpu - startup_cpu,
        "l1_rho": l1_error(rho, EXACT.sample(x, SOD_TIME).rho),
        "h_over_dx_dense": float(np.median(np.array(loaded["h"])[x < -0.1]) / np.median(np.diff(np.sort(x[x < -0.1])))),
        "particle_steps_per_s": x.size * loaded["count"] / solve,
    }


def tuned_step(python: str, n: int, tolerance: float = 0.10, log=print) -> dict:
    """The largest step with L1(rho) <= (1 + tolerance) of the default step's (module docstring):
    ``{"n", "default_step", "default_l1", "step", "l1", "tried": [[step, l1 or None], ...]}``."""
    base = peer_sod(python, n, DEFAULT_STEP, startup=False)
    if base["diverged"]:
        raise RuntimeError(f"PySPH's Sod with {n} particles fails at its own step {DEFAULT_STEP}")
    limit = (1.0 + tolerance) * base["l1_rho"]
    tried = [[DEFAULT_STEP, base["l1_rho"]]]

    def accurate(step: float) -> tuple:
        result = peer_sod(python, n, step, startup=False)
        good = not result["diverged"] and result["l1_rho"] <= limit
        tried.append([step, None if result["diverged"] else result["l1_rho"]])
        log(
            f"  PySPH N = {n}: dt = {step:.4g}: "
            + (
                "diverged"
                if result["diverged"]
                else f"L1(rho) = {result['l1_rho']:.4e} ({result['l1_rho'] / base['l1_rho'] - 1:+.1%})"
            )
            + ("" if good else ", rejected")
        )
        return good, result["l1_rho"]

    good_step, good_l1 = DEFAULT_STEP, base["l1_rho"]
    step = DEFAULT_STEP
    while True:
        step *= 1.25
        ok, l1 = accurate(step)
        if not ok:
            bad_step = step
            break
        good_step, good_l1 = step, l1
    for _ in range(2):
        middle = math.sqrt(good_step * bad_step)
        ok, l1 = accurate(middle)
        if ok:
            good_step, good_l1 = middle, l1
        else:
            bad_step = middle
    return {
        "n": n,
        "default_step": DEFAULT_STEP,
        "default_l1": base["l1_rho"],
        "step": good_step,
        "l1": good_l1,
        "tolerance": tolerance,
        "tried": tried,
    }


def tuned_steps(python: str, sizes, cache: str | None, log=print) -> dict:
    """:func:`tuned_step` per size; with ``cache`` (a JSON file), read from it when it holds every
    size for this PySPH, else searched and written to it."""
    version = subprocess.run(
        [python, "-c", "import pysph; print(pysph.__version__)"], capture_output=True, text=True, check=True
    ).stdout.strip()
    recorded = {}
    if cache and Path(cache).is_file():
        recorded = json.loads(Path(cache).read_text())
        if recorded.get("pysph") == version and all(str(n) in recorded["steps"] for n in sizes):
            log(f"PySPH's tuned steps read from {cache} (recorded {recorded['recorded']})")
            return {n: recorded["steps"][str(n)] for n in sizes}
    steps = {n: tuned_step(python, n, log=log) for n in sizes}
    if cache:
        Path(cache).write_text(
            json.dumps(
                {
                    "pysph": version,
                    "recorded": time.strftime("%Y-%m-%d"),
                    "steps": {str(n): s for n, s in steps.items()},
                },
                indent=1,
            )
        )
    return steps
