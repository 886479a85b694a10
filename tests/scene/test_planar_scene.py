"""The seed scene in 2D (fluid.dimension: 2): its schema, its plan, and its piston history
against the 1D seed run."""

import json

import numpy as np
import pytest
from scene_testing import ROOT, SEED

from cosim.api import simulate
from cosim.errors import ScenarioError
from cosim.plan import build_plan
from cosim.plots import plot_results
from cosim.scenario import load_scenario, reference_table
from fluid.planar import PlanarConfig

PLANAR_SEED = ROOT / "scenarios" / "seed_piston_2d.yaml"


def problems_of(*overrides, path=PLANAR_SEED):
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides)
    return info.value.problems


def test_the_reference_documents_the_dimension_and_the_channel():
    table = reference_table()
    assert "fluid.dimension" in table and "fsi_planar_fluid" in table and "fluid.channel_rows" in table


def test_the_plan_runs_the_planar_fluid_fmu_with_the_channel_of_the_scene():
    plan = build_plan(load_scenario(PLANAR_SEED, ["fluid.n_particles=100", "fluid.channel_rows=20"]), build=False)
    plan.close()
    assert plan.fluid.fmu.name == "fsi_planar_fluid"
    assert set(plan.fluid.parameters) == {"config", "wall_motion", "snapshot_times", "snapshot_file"}
    config = PlanarConfig.from_mapping(json.loads(plan.fluid.parameters["config"]))
    assert config.spacing == pytest.approx(0.01)
    assert config.periodic == {"y": (0.0, pytest.approx(0.2))}
    assert [(b.x_start, b.x_end, b.rho, b.p) for b in config.blocks] == [
        (0.0, 0.5, 1.0, 1.0e5),
        (0.5, 1.0, 10.0, 1.0e6),
    ]
    assert [(w.name, w.normal, w.motion) for w in config.walls] == [
        ("left", (1.0, 0.0), "moving"),
        ("right", (-1.0, 0.0), "fixed"),
    ]


@pytest.mark.parametrize(
    "overrides, key",
    [
        (("fluid.left=fixed", "fluid.right=piston"), "fluid.left"),
        (("fluid.effects.physical_viscosity={mu: 1.0e-5}",), "fluid.effects.physical_viscosity"),
        (("fluid.spacing=equal_mass",), "fluid.spacing"),
        (("fluid.n_particles=151",), "fluid"),  # the regions' edges fall between lattice spacings
    ],
)
def test_what_a_2d_scene_cannot_state_is_refused_naming_the_key(overrides, key):
    problems = problems_of(*overrides)
    assert any(p.startswith(key) for p in problems), problems


@pytest.mark.slow
def test_the_2d_seed_scene_follows_the_1d_seed_run_within_the_1d_resolution_error(tmp_path):
    """30 particles along the tube (33 mm), to 1.5 ms: the shock has reflected at the piston and
    pushed it 2.6 mm. The 2D history is closer to the 1D seed run (500 particles) than the 1D
    solver at the same spacing is (measured: 1.3 % against 10.9 % of the largest excursion)."""
    end = {"end_time": 1.5e-3}
    planar = simulate(
        PLANAR_SEED, {**end, "fluid.n_particles": 30, "output.snapshot_times": [1.0e-3]}, output=tmp_path / "planar.h5"
    )
    line = simulate(
        SEED, {**end, "fluid.n_particles": 30, "fluid.spacing": "equal_spacing", "output.snapshot_times": []}
    )
    reference = simulate(SEED, {**end, "output.snapshot_times": []})
    q2, q1, q = (r.arrays["interface/displacement"] for r in (planar, line, reference))
    scale = np.abs(q).max()
    assert scale > 2e-3
    planar_error, line_error = np.abs(q2 - q).max() / scale, np.abs(q1 - q).max() / scale
    assert planar_error <= line_error
    assert planar_error < 0.02
    # the load is the pressure integrated over the face: face length x depth = the piston area
    face = planar.arrays["diagnostics/fluid/face_length"]
    assert np.allclose(face, 24 * 1.0 / 30)
    force = planar.arrays["interface/force"]
    pressure = planar.arrays["diagnostics/fluid/wall_force"] / face
    assert np.allclose(force, -0.01 * (pressure - 1.0e5), rtol=1e-9, atol=1e-9)

    # the snapshot holds the plane's fields, and cosim plot draws them as images
    assert planar.arrays["fluid/y"].shape == planar.arrays["fluid/rho"].shape == (1, 30 * 24)
    assert planar.arrays["fluid/time"][0] == 1.0e-3
    written = plot_results(tmp_path / "planar.h5", tmp_path)
    assert sorted(p.name for p in written) == ["planar_fluid_t1ms.png", "planar_piston.png"]


def test_a_2d_scene_is_not_exported_as_an_ssp_package():
    from cosim.errors import CosimError
    from cosim.ssp.export import system_of_plan

    plan = build_plan(load_scenario(PLANAR_SEED), build=False)
    plan.close()
    with pytest.raises(CosimError, match="fluid.dimension 2 is not read back"):
        system_of_plan(plan)


def test_a_study_caches_a_2d_run_by_the_planar_fluid_fmu_sources():
    from cosim.study.expand import fmu_identity
    from fmus.build import content_hash

    assert fmu_identity(load_scenario(PLANAR_SEED))["fluid"] == content_hash("fsi_planar_fluid")
    assert fmu_identity(load_scenario(SEED))["fluid"] == content_hash("fsi_fluid")
