"""The exported seed scene runs in libcosim and in an FMPy master as ``cosim run`` runs it (Jacobi).

The seed scene, shortened to 1.2 ms (120 steps of 10 us: the shock reaches the piston at ~0.83 ms,
so the piston is pushed to ~0.75 mm by the end), ``coupling.strategy: parallel`` without a
predictor: both sides step from the values at t_n, as libcosim's fixed-step algorithm does. No
snapshots: a snapshot time inside a step cuts the fluid's CFL sub-steps there (~1e-6 relative
change of the pressure history), and the package leaves snapshots to the master running it.

The three masters make the same FMI calls with the same values but for the communication points:
libcosim counts time in integer nanoseconds (t_n = n * 10 000 ns, converted to seconds), ours is
t0 + n H, and the doStep arguments differ in the last bit. Measured: the histories of displacement,
velocity, force and pressure agree to 5e-14 of their largest values (docs/howto/ssp.md); the
tolerance 1e-11 leaves a factor 200 for round-off to grow and stays far below what a different
start gives: with a fluid FMU whose outputs were 0 until it left initialization, libcosim started
the piston with ~1000 N instead of 0.07 N and the displacement history differed by 1.5e-2.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from ssp_testing import ROOT, SEED, export

from cosim.api import simulate

SHORT = ("coupling.strategy=parallel", "coupling.predictor=none", "end_time=1.2e-3", "output.snapshot_times=[]")
TOLERANCE = 1e-11
QUANTITIES = ("displacement", "velocity", "force", "pressure")


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """(scenario, package, cosim's history {quantity: values at t_1 .. t_N})."""
    scenario, package = export(SEED, tmp_path_factory.mktemp("short") / "short.ssp", *SHORT)
    results = simulate(package)  # cosim run of the package itself
    assert results.complete
    return scenario, package, {q: results[f"interface/{q}"][1:] for q in QUANTITIES}


#: master -> the module of tools/ that runs a package with it
MASTERS = {"libcosim": "run_ssp_with_libcosim", "fmpy": "run_ssp_with_fmpy"}
#: cosim's interface quantity -> the connector the other masters report
CONNECTORS = {
    "displacement": "structure.displacement",
    "velocity": "structure.velocity",
    "force": "structure.force",
    "pressure": "fluid.wall_pressure",
}


@pytest.mark.parametrize("master", sorted(MASTERS))
def test_another_master_runs_the_package_as_cosim_does(short, master, monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "tools"))
    runner = importlib.import_module(MASTERS[master])
    scenario, package, ours = short
    times, series = runner.simulate(package)  # the stop time and the step from the package
    assert times[-1] == pytest.approx(scenario.timing.t1, rel=1e-12) and len(times) == scenario.timing.n_steps
    errors = {q: float(np.max(np.abs(series[c] - ours[q])) / np.max(np.abs(ours[q]))) for q, c in CONNECTORS.items()}
    assert max(errors.values()) < TOLERANCE, errors
    assert np.max(np.abs(ours["displacement"])) > 5e-4  # the piston moved: the comparison sees the coupling


def test_libcosim_takes_the_step_from_the_package(short):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    scenario, package, _ = short
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(package))  # no step given: its osp:FixedStepAlgorithm
    assert execution.step(1)
    assert execution.status().current_time == round(scenario.timing.H * 1e9)
