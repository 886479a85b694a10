"""``coupling.strategy: auto``: the strategy chosen for the scene's added-mass ratio rho c A H / m.

The light piston's gas next to the piston (rho = 1 kg/m3, p = 1e5 Pa, gamma = 1.4), its area
(0.01 m2) and step (1e-5 s) give rho c A H = 3.742e-5 kg; the mass sets the ratio. The expected
choices follow from the limits measured in docs/measurements/hard.md (CSS with the 2nd-order
predictor stable up to 1.86, implicit IQN-ILS reusing two steps up to 10, IQN-ILS without reuse
the fallback beyond) and the default margin 0.5: explicit up to 0.93, IQN-ILS with reuse up to 5,
without reuse above.
"""

import json
import math
from types import SimpleNamespace

import h5py
import pytest
from cosim_testing import ROOT

from cosim.errors import CapabilityError, ScenarioError
from cosim.master import run
from cosim.plan import build_plan, plan_data, plan_text
from cosim.plan.strategy_choice import choose_strategy
from cosim.scenario import load_scenario

LIGHT = ROOT / "scenarios" / "hard" / "light_piston.yaml"
RHO_C_A_H = 1.0 * math.sqrt(1.4 * 1e5 / 1.0) * 0.01 * 1e-5
AUTO = "coupling={mode: two_way, strategy: auto, step: 1.0e-5}"
STATE = {"canGetAndSetFMUstate": True}


def light(ratio, *overrides):
    return load_scenario(
        LIGHT, [AUTO, f"structure.parameters.mass={RHO_C_A_H / ratio!r}", "output.snapshot_times=[]", *overrides]
    )


def sides(fluid=STATE, structure=STATE):
    def side(label, capabilities):
        fmu = SimpleNamespace(name=f"{label}_fmu", capabilities=capabilities, flag_name=lambda flag: flag)
        return SimpleNamespace(label=label, fmu=fmu)

    return [side("fluid", fluid), side("structure", structure)]


@pytest.mark.parametrize(
    "ratio,margin,strategy,predictor",
    [
        (1e-3, 0.5, "serial_staggered", "second_order"),
        (0.1, 0.5, "serial_staggered", "second_order"),
        (0.92, 0.5, "serial_staggered", "second_order"),
        (0.94, 0.5, "implicit", "first_order"),
        (1.0, 0.5, "implicit", "first_order"),
        (10.0, 0.5, "implicit", "first_order"),
        (30.0, 0.5, "implicit", "first_order"),
        (1.6, 0.9, "serial_staggered", "second_order"),
        (1.7, 0.9, "implicit", "first_order"),
        (1.85, 1.0, "serial_staggered", "second_order"),
    ],
)
def test_auto_picks_explicit_below_the_margin_times_the_limit_else_implicit(ratio, margin, strategy, predictor):
    scenario = light(ratio, f"coupling.stability_margin={margin}")
    choice = choose_strategy(scenario, RHO_C_A_H / ratio, sides())
    assert choice.figures.ratio == pytest.approx(ratio, rel=1e-12)
    assert (choice.strategy, choice.options["predictor"]) == (strategy, predictor)
    assert f"rho c A H / m = {ratio:.3g}" in choice.reason
    if strategy == "implicit":
        # IQN-ILS reusing two steps within the margin times its limit (10), without reuse beyond
        reuse = {"reuse": 2} if ratio <= margin * 10.0 else {}
        assert choice.options["acceleration"] == {"name": "iqn-ils", **reuse}
        assert "not CSS, 2nd-order predictor" in choice.text()


def test_a_ratio_beyond_the_measured_range_still_gets_implicit_and_says_so():
    choice = choose_strategy(light(100.0), RHO_C_A_H / 100.0, sides())
    assert choice.strategy == "implicit"
    assert "beyond the largest ratio measured stable (10)" in choice.reason


def test_without_state_saving_auto_stays_explicit_where_that_is_stable():
    choice = choose_strategy(light(0.3), RHO_C_A_H / 0.3, sides(structure={}))
    assert (choice.strategy, choice.options["predictor"]) == ("serial_staggered", "second_order")


def test_auto_is_refused_when_no_strategy_the_fmus_support_is_stable():
    with pytest.raises(CapabilityError) as info:
        choose_strategy(light(5.0), RHO_C_A_H / 5.0, sides(structure={}))
    text = str(info.value)
    assert "coupling.strategy 'auto': no strategy is known to be stable for this scene (rho c A H / m = 5" in text
    assert ("implicit, iqn-ils: the structure FMU 'structure_fmu' declares canGetAndSetFMUstate=\"false\"") in text
    assert "CSS, 2nd-order predictor: rho c A H / m = 5 > 0.5 x its measured limit 1.86" in text
    assert "allowed: name a strategy these FMUs support (serial_staggered, subcycled, parallel)" in text


def test_without_an_acceleration_output_only_the_predictor_free_limit_applies():
    scenario = light(0.2, "structure.variables.acceleration=null")
    assert choose_strategy(scenario, RHO_C_A_H / 0.2, sides()).options == {"predictor": "none"}
    scenario = light(0.5, "structure.variables.acceleration=null")
    choice = choose_strategy(scenario, RHO_C_A_H / 0.5, sides())
    assert choice.strategy == "implicit"
    assert "needs the structure's acceleration output" in choice.text()


def test_an_unknown_mass_leaves_only_implicit_coupling_or_a_refusal():
    scenario = light(0.1)
    assert choose_strategy(scenario, None, sides()).strategy == "implicit"
    assert "ratio unknown" in choose_strategy(scenario, None, sides()).reason
    with pytest.raises(CapabilityError, match="map the structure's mass"):
        choose_strategy(scenario, None, sides(structure={}))


@pytest.mark.parametrize("margin", [0.0, 1.5])
def test_a_margin_outside_0_1_is_refused(margin):
    with pytest.raises(ScenarioError, match=f"coupling.stability_margin: {margin} is out of range"):
        light(0.1, f"coupling.stability_margin={margin}")


def test_auto_takes_no_options_of_the_strategy_it_may_choose():
    with pytest.raises(ScenarioError, match="coupling.predictor: unknown key"):
        light(0.1, "coupling.predictor=none")


def test_cosim_plan_prints_the_choice_and_why():
    plan = build_plan(light(10.0), build=False)
    assert plan.strategy.name == "implicit" and plan.scenario.coupling.requested_strategy == "auto"
    text = plan_text(plan)
    assert "chosen (auto)  implicit (predictor: first_order, acceleration: {'name': 'iqn-ils'})" in text
    assert "rho c A H / m = 10 (rho = 1 kg/m3, c = 374.2 m/s" in text
    data = plan_data(plan)["strategy_choice"]
    assert data["strategy"] == "implicit" and data["added_mass_ratio"] == pytest.approx(10.0)
    assert data["passed_over"]["CSS, 2nd-order predictor"] == "rho c A H / m = 10 > 0.5 x its measured limit 1.86"


def test_the_run_records_the_choice_in_its_summary_and_results(tmp_path):
    out = tmp_path / "auto.h5"
    summary = run(light(0.1, "end_time=2e-4", "fluid.n_particles=60"), out, progress=False)
    assert summary.complete and summary.strategy == "serial_staggered"
    assert "chosen (auto)  rho c A H / m = 0.1" in summary.text()
    with h5py.File(out, "r") as f:
        recorded = json.loads(f.attrs["strategy_choice"])
        assert f.attrs["strategy"] == "serial_staggered"
        assert "strategy: auto" in f.attrs["scenario_yaml"]
    assert recorded == summary.extras["strategy_choice"]
    assert recorded["options"] == {"predictor": "second_order"}


C_MAP = (
    "structure.variables={force: F, displacement: s, velocity: v, acceleration: a}",
    "structure.parameter_names={mass: m}",
    "structure.input_hold=constant",
)


@pytest.mark.parametrize("mass,outcome", [(0.5, "serial_staggered"), (1e-6, "refused")])
def test_a_foreign_fmus_mass_comes_from_its_mapped_parameter(project_fmus, tmp_path, mass, outcome):
    """The C structure FMU (no state saving) with its mass mapped: 0.5 kg gives rho c A H / m = 7.5e-5
    (explicit), 1e-6 kg gives 37 and no strategy it supports is stable there."""
    scenario = load_scenario(
        ROOT / "scenarios" / "seed_piston.yaml",
        [
            AUTO,
            "end_time=1e-4",
            "fluid.n_particles=50",
            "output.snapshot_times=[]",
            f"structure.fmu={project_fmus['c_structure']}",
            *C_MAP,
            f"structure.parameters={{m: {mass}, d: 0.01, k: 1.0e5}}",
        ],
    )
    if outcome == "refused":
        out = tmp_path / "never.h5"
        with pytest.raises(CapabilityError, match="rho c A H / m = 37.4") as info:
            run(scenario, out, progress=False)
        assert "the structure FMU 'c_structure' declares canGetAndSetFMUstate=\"false\"" in str(info.value)
        assert not out.exists()
    else:
        plan = build_plan(scenario)
        assert plan.strategy.name == outcome and plan.strategy_choice.figures.mass == mass
        plan.close()


def test_one_way_coupling_has_no_added_mass_and_gets_the_cheapest_strategy():
    choice = choose_strategy(light(30.0, "coupling.mode=one_way"), RHO_C_A_H / 30.0, sides(structure={}))
    assert (choice.strategy, choice.options["predictor"]) == ("serial_staggered", "second_order")
    assert "the gas's wall does not move (coupling.mode one_way)" in choice.reason
