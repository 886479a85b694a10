"""A structure that starts displaced, and the copyable scenario with a foreign (C) structure FMU.

The fluid is initialised before the structure (the structure's initial force is the fluid's wall
pressure), so its wall starts at the configured tube end: a structure starting displaced is
refused before the run, with the way to start displaced that the message gives (tube end at the
piston, displacement connection offset) checked here to be an exact translation of the problem.
"""

import json

import h5py
import numpy as np
import pytest
from cosim_testing import ROOT, seed

from cosim.errors import CapabilityError, CosimError, ScenarioError
from cosim.master import run
from cosim.plan import build_plan
from cosim.results import read_results
from cosim.scenario import load_scenario

C_SCENARIO = ROOT / "scenarios" / "seed_piston_c_structure.yaml"
SHORT = ("end_time=1.0e-3", "fluid.n_particles=200", "output.snapshot_times=[]")
NO_SPRING = "structure.effects={damping: {coefficient: 0.01}}"


def test_builtin_structure_starting_displaced_is_refused_before_the_run(project_fmus, tmp_path):
    out = tmp_path / "never.h5"
    with pytest.raises(ScenarioError) as info:
        run(seed(*SHORT, "structure.parameters.x0=0.01"), out, progress=False)
    (problem,) = info.value.problems
    assert problem.startswith(
        "structure.parameters.x0: 0.01 m would start the gas's wall 0.01 m from its "
        "configured position (fluid.tube.x_left = 0.0)"
    )
    assert "Allowed: an initial wall displacement of 0" in problem
    assert "(fluid.tube.x_left = 0.01 and fluid.regions[0].x_start = 0.01)" in problem
    assert "the offset -0.01" in problem
    assert not out.exists()
    # one_way: the gas's wall never moves, so a displaced structure is fine
    build_plan(seed(*SHORT, "structure.parameters.x0=0.01", "coupling.mode=one_way"), build=False)


def test_the_suggested_displaced_start_is_the_translated_problem(project_fmus, tmp_path):
    """Tube, gas and piston all shifted by 1 cm (no spring, so nothing else depends on q): the piston
    history is the original one plus 1 cm, the wall pressure the same, to round-off."""
    shift = 0.01
    shifted = (
        f"fluid.tube={{x_left: {shift}, x_right: {1.0 + shift}}}",
        f"fluid.regions[0]={{x_start: {shift}, x_end: {0.5 + shift}, rho: 1.0, p: 1.0e5}}",
        f"fluid.regions[1]={{x_start: {0.5 + shift}, x_end: {1.0 + shift}, rho: 10.0, p: 1.0e6}}",
        f"structure.parameters.x0={shift}",
        "connections=[{from: fluid.wall_pressure, to: structure.force, factor: -0.01, offset: 1000.0}, "
        f"{{from: structure.displacement, to: fluid.wall_displacement, offset: {-shift}}}, "
        "{from: structure.velocity, to: fluid.wall_velocity}]",
    )
    plain = run(seed(*SHORT, NO_SPRING), tmp_path / "plain.h5", progress=False)
    moved = run(seed(*SHORT, NO_SPRING, *shifted), tmp_path / "moved.h5", progress=False)
    assert plain.complete and moved.complete, (plain.reason, moved.reason)
    a, b = read_results(tmp_path / "plain.h5"), read_results(tmp_path / "moved.h5")
    q = a["interface/displacement"]
    assert np.max(np.abs(q)) > 1e-4  # the shock has pushed the piston
    assert b["interface/displacement"][0] == shift
    np.testing.assert_allclose(b["interface/displacement"] - shift, q, rtol=0, atol=1e-9 * np.max(np.abs(q)) + 1e-15)
    np.testing.assert_allclose(b["interface/pressure"], a["interface/pressure"], rtol=1e-9)
    assert moved.interface_energy_J == pytest.approx(plain.interface_energy_J, rel=1e-6, abs=1e-12)


def test_foreign_structure_starting_displaced_stops_before_the_first_step(project_fmus, tmp_path):
    """The C FMU's s0 is its own parameter, unknown to the plan: the master checks the structure's
    initial output before the first step."""
    out = tmp_path / "c.h5"
    scenario = load_scenario(C_SCENARIO, list(SHORT) + ["structure.parameters.s0=0.01"])
    with pytest.raises(CosimError) as info:
        run(scenario, out, progress=False)
    text = str(info.value)
    assert text.startswith(
        "cannot start the run: structure output s at the start (the FMU's initial "
        "displacement): 0.01 m would start the gas's wall 0.01 m from its configured position"
    )
    with h5py.File(out) as f:
        assert not f.attrs["complete"] and f.attrs["steps_done"] == 0
        assert f.attrs["reason"] == text
        assert "fmi2DoStep" not in json.loads(f.attrs["fmu_calls"])["fluid"]


def test_c_structure_scenario_maps_roles_effects_and_parameters():
    scenario = load_scenario(C_SCENARIO)
    assert scenario.structure.project_fmu == "c_structure" and scenario.structure.path is None
    plan = build_plan(scenario, build=False)
    assert plan.structure.inputs == ["F"] and plan.structure.outputs == ["s", "v", "a"]
    assert plan.structure.parameters == {
        "m": 0.5,
        "h_max": 1e-6,
        "k": 1e5,
        "k3": 0.0,
        "d": 0.01,
    }
    assert plan.structure.fmu.path.name == "c_structure.fmu"
    assert scenario.structure.input_hold == "constant" and not plan.notes
    with pytest.raises(ScenarioError) as info:
        load_scenario(C_SCENARIO, ["structure.fmu=c_structur"])
    assert info.value.problems == [
        "structure.fmu: 'c_structur' is neither a project FMU nor an FMU file; did you "
        "mean 'c_structure'? allowed: 'builtin', 'c_structure', 'c_structure3' or the path "
        "of a .fmu file"
    ]


def test_c_structure_scenario_runs_and_its_name_is_the_built_fmu(project_fmus, tmp_path):
    """Named or given by its file, the same FMU gives the same run, bit for bit. Against the builtin
    HHT FMU (linear load) the held force lags by H/2 on average: |dq| <~ (H/2) max|v|; we allow
    H max|v| (the reasoning of test_seed_fmus.py's comparison of the two FMUs)."""
    named = run(load_scenario(C_SCENARIO, list(SHORT)), tmp_path / "c.h5", progress=False)
    assert named.complete, named.reason
    assert named.fmu_calls["structure"]["fmi2DoStep"] == 100
    by_path = run(
        load_scenario(C_SCENARIO, list(SHORT) + [f"structure.fmu={project_fmus['c_structure']}"]),
        tmp_path / "path.h5",
        progress=False,
    )
    builtin = run(seed(*SHORT), tmp_path / "b.h5", progress=False)
    assert by_path.complete and builtin.complete
    c, p, b = (read_results(tmp_path / f"{n}.h5") for n in ("c", "path", "b"))
    assert np.array_equal(c["interface/displacement"], p["interface/displacement"])
    assert np.max(np.abs(b["interface/displacement"])) > 1e-4
    gap = np.max(np.abs(c["interface/displacement"] - b["interface/displacement"]))
    assert 0 < gap < 1e-5 * np.max(np.abs(b["interface/velocity"]))


def test_c_structure_scenario_refuses_implicit_before_the_run(project_fmus, tmp_path):
    out = tmp_path / "never.h5"
    with pytest.raises(CapabilityError) as info:
        run(load_scenario(C_SCENARIO, list(SHORT) + ["coupling.strategy=implicit"]), out, progress=False)
    assert (
        "strategy 'implicit' needs canGetAndSetFMUstate=\"true\" but the structure FMU 'c_structure' "
        "(c_structure.fmu) declares it false" in str(info.value)
    )
    assert "strategies these FMUs support: serial_staggered, subcycled, parallel" in str(info.value)
    assert not out.exists()
