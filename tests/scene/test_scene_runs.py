"""Scenes through the master and the real FMUs: only what a scene names runs, and it is recorded."""

import h5py
import numpy as np
import pytest
from scene_testing import seed

import fluid
import fmus.build
from cosim import fmi
from cosim.master import run
from cosim.results import read_results

ALL_FLUID = "fluid.effects={" + ", ".join(f"{name}: {{}}" for name in fluid.EFFECTS) + "}"


def run_scene(tmp_path, name, *overrides, **kwargs):
    out = tmp_path / f"{name}.h5"
    summary = run(seed(*overrides), out, progress=False, **kwargs)
    assert summary.complete, summary.reason
    return summary, read_results(out)


def test_coupling_none_never_builds_loads_or_instantiates_a_structure_fmu(project_fmus, tmp_path, monkeypatch):
    ensured, loaded, instantiated = [], [], []
    real_ensure, real_init, real_instantiate = fmus.build.ensure_fmu, fmi.FMU.__init__, fmi.FMU.instantiate

    def ensure(name, build_dir=None):
        ensured.append(name)
        return real_ensure(name, build_dir)

    def load(self, path):
        loaded.append(str(path))
        real_init(self, path)

    def instantiate(self, label, *args, **kwargs):
        instantiated.append(label)
        return real_instantiate(self, label, *args, **kwargs)

    monkeypatch.setattr(fmus.build, "ensure_fmu", ensure)
    monkeypatch.setattr(fmi.FMU, "__init__", load)
    monkeypatch.setattr(fmi.FMU, "instantiate", instantiate)
    summary, res = run_scene(tmp_path, "none", "coupling.mode=none")
    assert ensured == ["fsi_fluid"] and instantiated == ["fluid"]
    assert not any("structure" in path for path in loaded)
    assert list(summary.fmu_calls) == ["fluid"] and summary.strategy == "fluid_only"
    assert "diagnostics/structure/damping_work" not in res
    with h5py.File(tmp_path / "none.h5") as f:
        assert list(f["effects/structure"]) == [] and f["effects"].attrs["coupling"] == "none"
    # the same scene with the coupling on does build and instantiate the structure
    ensured.clear(), instantiated.clear()
    run_scene(tmp_path, "two_way")
    assert ensured == ["fsi_fluid", "fsi_structure"] and instantiated == ["fluid", "structure"]


#: twice the gas's pressure behind the piston: 1 kN pushes it into the gas from the start
PUSH = "piston.ambient_pressure=2.0e5"


def test_one_way_leaves_the_fluids_wall_fixed_while_the_structure_moves(project_fmus, tmp_path):
    # the energy guard does not apply: the structure's work is all interface energy by construction
    summary, one_way = run_scene(
        tmp_path, "one_way", "coupling.mode=one_way", PUSH, "coupling.guard.max_interface_energy=1.0e-9"
    )
    assert "one_way" in summary.extras["energy_balance"]["not_available"]
    _, rigid = run_scene(tmp_path, "rigid", "coupling.mode=none", PUSH)
    _, two_way = run_scene(tmp_path, "two_way", PUSH)
    assert np.all(one_way["interface/fluid_displacement"] == 0.0) and np.all(one_way["interface/fluid_velocity"] == 0.0)
    assert np.max(one_way["interface/displacement"]) > 1e-4  # the piston moved into the gas (~0.3 mm)
    # the gas saw a fixed wall: the rigid tube's, bit for bit
    for key in ("x", "rho", "u", "p", "e"):
        assert np.array_equal(one_way[f"fluid/{key}"], rigid[f"fluid/{key}"]), key
    assert np.array_equal(one_way["interface/pressure"], rigid["interface/pressure"])
    # and the structure still got the force: that of the fixed wall's pressure
    area, p_amb = 0.01, 2.0e5
    np.testing.assert_allclose(one_way["interface/force"], -area * (one_way["interface/pressure"] - p_amb), rtol=1e-12)
    # the gas did no work on a wall that did not move; the structure's work is all interface energy
    assert np.all(one_way["energy/fluid_work"] == 0.0)
    np.testing.assert_array_equal(one_way["energy/interface_energy"], one_way["energy/structure_work"])
    # two-way coupling moves the wall, and the gas feels it
    assert np.max(two_way["interface/fluid_displacement"]) > 1e-4
    assert not np.array_equal(two_way["fluid/p"], rigid["fluid/p"])


def test_switching_the_damping_off_gives_zero_damping_work_and_the_spring_off_zero_strain(project_fmus, tmp_path):
    _, damped = run_scene(tmp_path, "damped", PUSH, "structure.effects.damping.coefficient=50.0")
    _, undamped = run_scene(tmp_path, "undamped", PUSH, "structure.effects.damping=false")
    _, free = run_scene(tmp_path, "free", PUSH, "structure.effects={}")
    assert damped["diagnostics/structure/damping_work"][-1] > 1e-6
    assert np.all(undamped["diagnostics/structure/damping_work"] == 0.0)
    assert np.all(free["diagnostics/structure/strain_energy"] == 0.0)
    assert np.max(np.abs(undamped["diagnostics/structure/strain_energy"])) > 0.0
    # the fluid knows nothing of the structure's effects: until the piston moves differently it is the same
    assert np.array_equal(damped["interface/pressure"][:2], undamped["interface/pressure"][:2])


@pytest.mark.parametrize("name", sorted(fluid.EFFECTS))
def test_a_switched_off_fluid_effect_is_never_evaluated_in_the_fmu(project_fmus, tmp_path, name):
    summary, _ = run_scene(
        tmp_path, name, ALL_FLUID, f"fluid.effects.{name}=false", "end_time=1.0e-4", "output.snapshot_times=[]"
    )
    report = summary.effect_costs
    assert name not in report["fluid"]
    assert not any(name in part.split("+") for part in report["fluid_core"])  # nor inside a fused kernel
    assert set(report["fluid"]) == set(fluid.EFFECTS) - {name}
    for other, entry in report["fluid"].items():
        assert entry["evaluations"] > 0, other
        assert entry["seconds"] > 0 or "evaluated_in" in entry, other


def test_the_results_and_the_summary_list_the_effects_that_ran_and_their_time(project_fmus, tmp_path):
    summary, _ = run_scene(tmp_path, "seed", "fluid.effects.heat_conduction={alpha: 0.5}")
    with h5py.File(tmp_path / "seed.h5") as f:
        effects = f["effects"]
        assert effects.attrs["coupling"] == "two_way" and effects.attrs["costs_reported"]
        assert sorted(effects["fluid"]) == [
            "artificial_viscosity",
            "heat_conduction",
            "mirror_particles",
            "variable_smoothing_length",
        ]
        conduction = effects["fluid/heat_conduction"].attrs
        assert conduction["parameters"] == '{"alpha": 0.5, "alpha_pressure": 0.0}'
        assert conduction["evaluations"] > 0 and conduction["seconds"] > 0
        seconds = [g.attrs["seconds"] for side in ("fluid", "fluid_core") for g in effects[side].values()]
        assert sum(seconds) == pytest.approx(effects.attrs["fluid_seconds"], rel=1e-12)
        assert sorted(effects["structure"]) == ["ambient_pressure", "damping", "spring"]
        assert effects["structure/damping"].attrs["fmu_parameters"] == '{"damping": 0.01}'
        assert '"fluid.heat_conduction"' in f.attrs["effects"]
    text = summary.text()
    assert "  coupling       two_way" in text
    assert "heat_conduction {alpha: 0.5, alpha_pressure: 0}: " in text and " evaluations" in text
    assert "  structure      spring {stiffness: 100000, stiffness_cubic: 0}" in text
    assert "fluid core     " in text and "neighbour_search" in text


def test_a_zero_body_force_and_conduction_at_rest_change_nothing_through_the_fmu(project_fmus, tmp_path):
    at_rest = ("fluid.regions=[{x_start: 0.0, x_end: 1.0, rho: 1.2, p: 1.0e5}]", "coupling.mode=none")
    _, plain = run_scene(tmp_path, "plain", *at_rest)
    _, added = run_scene(
        tmp_path, "added", *at_rest, "fluid.effects.body_force={g: 0.0}", "fluid.effects.heat_conduction=true"
    )
    for key in ("x", "rho", "u", "p", "e"):
        assert np.array_equal(plain[f"fluid/{key}"], added[f"fluid/{key}"]), key
