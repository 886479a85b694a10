"""The divergence guard on the project's FMUs: what it stops, what it lets finish, and its message.

Thresholds and why (``cosim/guard.py``, measured by ``studies/stability/sweep.py``): the interface
energy against ``0.02 (E_0 + G)`` every step, the energy balance error against ``0.05 (E_0 + G)``
every 64 steps (``E_0`` the gas's initial energy, ``G`` the gross work of the gas on the wall).
"""

import json
import math
import re

import pytest
from cosim_testing import ROOT

from cosim.errors import DivergenceError
from cosim.master import run
from cosim.results import read_results
from cosim.scenario import load_scenario, resolve_data
from cosim.stability import initial_gas_energy

HARD = ROOT / "scenarios" / "hard"
RHO_C_A_H = 1.0 * math.sqrt(1.4e5) * 0.01 * 1e-5  # kg: the light piston's gas over one step
# a collapsing SPH step is a failure in a few steps, not hours (as in studies/stability/sweep.py)
QUICK = ["output.snapshot_times=[]", "fluid.max_substeps=1000"]


def light(ratio, *overrides):
    return load_scenario(
        HARD / "light_piston.yaml",
        QUICK + [f"structure.parameters.mass={RHO_C_A_H / ratio!r}", "coupling.strategy=serial_staggered", *overrides],
    )


@pytest.mark.slow
def test_saturated_oscillation_of_explicit_staggering_is_stopped_by_the_energy_balance(project_fmus, tmp_path):
    """CSS with the first-order predictor at rho c A H / m = 2.5 (its explicit limit is 0.8,
    docs/measurements/hard.md): the wall shakes (up to 400 m/s) while the interface energy stays at 0.67 %
    of E_0, below the 2 % the interface-energy test allows; the closed system's energy is 6.6 % off by
    step 64 (the sweeps' stable runs stay below 0.92 %). At ratio 2 the oscillation saturates and
    decays with the current fluid (4.8 % energy error by 2 ms, below the 5 % allowed)."""
    out = tmp_path / "fo2.h5"
    with pytest.raises(DivergenceError) as info:
        run(light(2.5, "coupling.predictor=first_order"), out, progress=False)
    text = str(info.value)
    assert text.startswith("energy balance broken at t = 0.00064 s (step 64): the closed system's energy changed by ")
    assert "coupling.guard.max_energy_error" in text
    terms = re.search(r"terms: (.*?)\. Likely", text).group(1).split(", ")
    assert terms[0].startswith("wall pressure mismatch ")  # the largest first: 157 J of 173 J measured
    assert "Likely cause: the added-mass instability of explicit staggering, rho c A H / m = 2.5 " in text
    res = read_results(out)
    assert not res["attrs"]["complete"] and res["attrs"]["steps_done"] == 64
    e_int = abs(res["energy/interface_energy"]).max()
    assert e_int < 0.02 * initial_gas_energy(res_scenario(res))  # what the interface-energy test alone missed


def res_scenario(res):
    """The scenario a results file records, resolved again."""
    import yaml

    return resolve_data(yaml.safe_load(res["attrs"]["scenario_yaml"]))


def test_the_balance_test_can_be_switched_off_with_null(project_fmus, tmp_path):
    scenario = light(2.5, "coupling.predictor=first_order", "coupling.guard.max_energy_error=null", "end_time=7.0e-4")
    summary = run(scenario, tmp_path / "off.h5", progress=False)  # 70 steps: past step 64, not yet collapsed
    assert summary.complete
    assert summary.extras["energy_balance"]["max_abs_error_J"] > 0.05 * initial_gas_energy(scenario)


def test_fast_instability_is_stopped_by_the_interface_energy_test(project_fmus, tmp_path):
    with pytest.raises(DivergenceError) as info:
        run(light(10.0, "coupling.predictor=none"), tmp_path / "no10.h5", progress=False)
    text = str(info.value)
    assert text.startswith("coupling instability at t = 6e-05 s (step 6): the coupling scheme created ")
    assert "of the energy in play, E_0 + G = " in text and "coupling.guard.max_interface_energy" in text
    assert "rho c A H / m = 10 " in text


@pytest.mark.slow
def test_first_order_error_on_a_large_exchange_is_not_called_an_instability(project_fmus, tmp_path):
    """CSS without a predictor on the hard compression: the ambient pressure does 3.6 E_0 of work on
    the gas, and the O(H) interface energy reaches 3.8e-2 E_0 (the former test, 1e-2 E_0, stopped the
    run at step 760) but only 1.1e-2 of E_0 + G; the energy balance closes to 1.2 % of the gross wall
    work: inaccurate in proportion to the energy exchanged, not unstable."""
    scenario = load_scenario(
        HARD / "hard_compression.yaml", QUICK + ["coupling.strategy=serial_staggered", "coupling.predictor=none"]
    )
    summary = run(scenario, tmp_path / "hc.h5", progress=False)
    assert summary.complete, summary.reason
    e_0 = initial_gas_energy(scenario)
    res = read_results(tmp_path / "hc.h5")
    assert abs(res["energy/interface_energy"]).max() > 0.02 * e_0
    assert summary.extras["energy_balance"]["relative_error"] < 0.02


def test_a_saturated_oscillation_that_finishes_ends_with_a_warning(project_fmus, tmp_path):
    """CSS with the first-order predictor at rho c A H / m = 2 (its limit is 0.8): the wall shakes
    (up to 450 m/s), then the oscillation decays; the balance error, 4.8e-2 of E_0 + G, passes the
    stopping test, but it is 0.74 of the gross work of the gas on the piston."""
    out = tmp_path / "fo2.h5"
    summary = run(light(2.0, "coupling.predictor=first_order"), out, progress=False)
    assert summary.complete
    [warning] = summary.warnings
    assert warning.startswith("the energy balance is off by ")
    assert "of the gross work of the gas on the piston" in warning and "coupling.guard.warn_energy_error" in warning
    assert "do not trust this result" in warning
    assert "The largest term is wall pressure mismatch" in warning
    assert "rho c A H / m = 2 " in warning
    assert "  WARNING        the energy balance is off by" in summary.text()
    assert read_results(out)["attrs"]["warnings"] == json.dumps(summary.warnings)


def test_a_stable_run_has_no_warning_and_the_warning_can_be_switched_off(project_fmus, tmp_path):
    stable = run(light(0.5, "coupling.predictor=second_order"), tmp_path / "p2.h5", progress=False)
    assert stable.complete and stable.warnings == []
    off = run(
        light(2.0, "coupling.predictor=first_order", "coupling.guard.warn_energy_error=null"),
        tmp_path / "off2.h5",
        progress=False,
    )
    assert off.complete and off.warnings == []
