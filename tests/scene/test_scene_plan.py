"""The run plan is assembled from the scene: only the named terms, only the FMUs it needs."""

import json

import pytest
from scene_testing import rigid, seed

import fmus.build
from cosim.cli import main
from cosim.errors import ScenarioError
from cosim.plan import build_plan, estimate_run, plan_data, plan_text

C_MAP = (
    "structure.variables={force: F, displacement: s, velocity: v, acceleration: a}",
    "structure.parameters={m: 0.5, h_max: 1.0e-6}",
)


@pytest.fixture
def nothing_built(monkeypatch):
    """Fail any build: what is tested here must not build (or even check by building) an FMU."""

    def refuse(name, build_dir=None):
        raise AssertionError(f"ensure_fmu({name!r}) called")

    monkeypatch.setattr(fmus.build, "ensure_fmu", refuse)
    monkeypatch.setattr(fmus.build, "build_all", refuse)


def planned(scenario, build=False):
    plan = build_plan(scenario, build=build)
    plan.close()
    return plan


def test_the_fluid_fmu_gets_only_the_named_effects(nothing_built):
    plan = planned(seed("fluid.effects.heat_conduction={alpha: 0.5}", "fluid.effects.variable_smoothing_length=false"))
    config = json.loads(plan.fluid.parameters["config"])
    assert config["effects"] == {
        "artificial_viscosity": {"a": 1.0, "b": 1.0, "phi_factor": 0.1},
        "mirror_particles": {},
        "heat_conduction": {"alpha": 0.5, "alpha_pressure": 0.0},
    }
    assert config["left_wall"] == "moving" and config["right_wall"] == "fixed"


@pytest.mark.parametrize(
    "mode, wall, strategy",
    [
        ("two_way", "moving", "serial_staggered"),
        ("one_way", "moving", "serial_staggered"),
        ("none", "fixed", "fluid_only"),
    ],
)
def test_the_coupling_mode_chooses_the_sides_the_wall_and_the_strategy(nothing_built, mode, wall, strategy):
    plan = planned(seed(f"coupling.mode={mode}"))
    assert json.loads(plan.fluid.parameters["config"])["left_wall"] == wall
    assert plan.strategy.name == strategy
    assert (plan.structure is None) == (mode == "none")
    assert plan.system_class is plan.scenario.coupling.mode.system_class
    if mode == "none":
        assert [s.label for s in plan.sides] == ["fluid"]
        assert any("coupling.strategy 'serial_staggered' is not used" in n for n in plan.notes)
        assert any("the structure section is not used" in n for n in plan.notes)


def test_structure_effects_become_the_builtin_fmus_parameters_and_off_is_zero(nothing_built):
    on = planned(seed("structure.effects.spring={stiffness: 2.0e5, stiffness_cubic: 1.0e9}")).structure.parameters
    assert (on["stiffness"], on["stiffness_cubic"], on["damping"]) == (2.0e5, 1.0e9, 0.01)
    off = planned(seed("structure.effects={}")).structure.parameters
    assert (off["stiffness"], off["stiffness_cubic"], off["damping"]) == (0.0, 0.0, 0.0)  # not the FMU's defaults
    assert off["mass"] == 0.5 and off["alpha"] == -0.05


def test_a_foreign_fmu_gets_the_effects_it_maps_and_keeps_its_own_parameters_otherwise(project_fmus):
    c_fmu = f"structure.fmu={project_fmus['c_structure']}"
    mapped = planned(seed(c_fmu, *C_MAP, "structure.parameter_names={stiffness: k, stiffness_cubic: k3, damping: d}"))
    params = mapped.structure.parameters
    assert (params["k"], params["k3"], params["d"], params["m"]) == (1.0e5, 0.0, 0.01, 0.5)
    assert not mapped.notes
    unmapped = planned(seed(c_fmu, *C_MAP, "structure.parameters={m: 0.5, k: 3.0e4}"))
    assert unmapped.structure.parameters == {"m": 0.5, "k": 3.0e4}
    assert unmapped.notes == [
        "structure.effects on the foreign FMU 'c_structure': stiffness = 100000, stiffness_cubic = 0, "
        "damping = 0.01 not set (no structure.parameter_names for them): the FMU's own "
        "parameters apply"
    ]
    with pytest.raises(ScenarioError) as info:
        planned(seed(c_fmu, *C_MAP, "structure.parameter_names={damping: dd}"))
    assert info.value.problems == [
        "structure.parameter_names.damping: FMU 'c_structure' has no parameter 'dd' "
        "(did you mean 'd'?); its parameters: F, m, d, k, k3, s0, v0, h_max"
    ]


def test_cosim_plan_prints_what_will_run_and_builds_nothing(nothing_built, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv(fmus.build.BUILD_DIR_ENV, str(tmp_path / "empty"))  # no FMU built there: "to be built"
    from scene_testing import SEED

    assert main(["plan", str(SEED), "--set", "fluid.effects.heat_conduction=true", "--no-estimate"]) == 0
    text = capsys.readouterr().out
    for line in (
        "coupling       two_way: the gas pushes the piston, the piston moves the gas's wall",
        f"fluid        fsi_fluid  {tmp_path / 'empty' / 'fsi_fluid.fmu'}  (project FMU, to be built before the "
        "run (not built yet))",
        "heat_conduction {alpha: 1, alpha_pressure: 0}",
        "not computed: physical_viscosity, wall_repulsion, body_force",
        "damping {coefficient: 0.01} -> damping = 0.01",
        "ambient_pressure {pressure: 100000} (piston.ambient_pressure) -> force = -0.01 p + 1000 N",
        "strategy       serial_staggered (predictor: second_order)",
        "coupling steps 3000 of 1e-05 s, from 0 s to 0.03 s",
    ):
        assert line in text, line
    assert not (tmp_path / "empty").exists()


def test_cosim_plan_json_of_a_rigid_tube_names_no_structure(nothing_built, capsys):
    from scene_testing import RIGID

    assert main(["plan", str(RIGID), "--json", "--no-estimate"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["fmus"]) == ["fluid"] and data["structure_parameters"] is None
    assert data["coupling"]["mode"] == "none" and data["strategy"]["name"] == "fluid_only"
    assert data["effects"]["structure"] == {} and data["coupling_steps"] == 80


def test_the_estimate_counts_the_fluid_sub_steps_of_the_probed_window_exactly(project_fmus, tmp_path):
    # the probe runs the fluid FMU's own solver with the scene's configuration on the same tick grid:
    # over the probed coupling steps its sub-steps are the run's, exactly (walls at rest in both)
    from cosim.master import run

    scenario = rigid("end_time=4.0e-4", "output.snapshot_times=[]")  # 40 coupling steps, the probe takes 2
    plan = build_plan(scenario, build=False)
    plan.close()
    estimate = estimate_run(plan)
    assert estimate.probe_steps == 2 and estimate.coupling_steps == 40
    probed = rigid(f"end_time={2 * 1e-5!r}", "output.snapshot_times=[]")
    summary = run(probed, tmp_path / "probe.h5", progress=False)
    import fluid

    stages = len(fluid.INTEGRATORS[scenario.fluid.config()["integrator"]].ALPHA)  # the pressure term once per stage
    real = summary.effect_costs["fluid_core"]["pressure"]["evaluations"] / stages
    assert estimate.probe_substeps == real
    assert estimate.first_cfl_step > 0 and estimate.seconds_per_substep > 0
    assert estimate.total_seconds == pytest.approx(estimate.coupling_steps * estimate.seconds_per_step)
    text = plan_text(plan, estimate)
    assert f"~{estimate.fluid_substeps} CFL sub-steps" in text and "cost estimate  ~" in text
    assert plan_data(plan, estimate)["estimate"]["structure_seconds_per_step"] == 0.0


def test_the_estimated_sub_steps_of_a_whole_run_are_close_to_the_runs():
    # the time-step probe runs the whole span at a quarter of the particles: here the dense gas expands
    # and the waves reflect, so the initial CFL step alone is off by 22 %; the run's sub-steps are
    # counted with the fluid FMU's own solver on the same tick grid (equal to the FMU's: test above)
    import fluid

    scenario = rigid("end_time=1.5e-2", "output.snapshot_times=[]", "fluid.n_particles=400")
    plan = build_plan(scenario, build=False)
    plan.close()
    estimate = estimate_run(plan)
    assert estimate.coarse_particles == 100  # 400 / 4
    solver = fluid.SPHSolver(fluid.FluidConfig.from_mapping(scenario.fluid.config()))
    real = sum(solver.advance((k + 1) * 1e-5) for k in range(plan.n_steps))
    initial_only = estimate.coupling_steps * estimate.probe_substeps / estimate.probe_steps
    assert abs(initial_only / real - 1.0) > 0.15  # measured +22 %
    assert abs(estimate.fluid_substeps / real - 1.0) < 0.06  # measured -1.2 %
