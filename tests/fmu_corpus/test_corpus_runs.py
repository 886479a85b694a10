"""The corpus FMUs run the seed case as they are, or are refused before the run naming what is missing.

Each runnable FMU holds its force over a step (it declares no input interpolation), so it is
compared with the builtin HHT structure holding its force too (``input_hold: constant``): the
two histories then differ by the two integrators' errors, plus what the gas makes of that
difference. Each integrator's own error is measured in the same run: its displacement against
the exact response of the oscillator to the very force it was given (:func:`exact_response`).
"""

import json

import h5py
import numpy as np
import pytest
from corpus_testing import FLIPPED_CONNECTIONS, MAPPINGS, SEED, SHORT, TO_PISTON, corpus_scenario, exact_response

from cosim.errors import CapabilityError, CosimError, FMUCallError, ScenarioError
from cosim.master import run
from cosim.plan import build_plan
from cosim.results import read_results
from cosim.scenario import load_scenario


def _history(path):
    res = read_results(path)
    return res["interface/time"], res["interface/displacement"], res["interface/force"]


@pytest.fixture(scope="module")
def held_references(project_fmus, tmp_path_factory):
    """Two structures holding their force: the builtin HHT one and the C RK4 one at h_max = 1e-7
    (integration error ~1e-16 m: the exact oscillator), each with its own integration error."""
    folder = tmp_path_factory.mktemp("references")
    out = {}
    for label, scenario in (
        ("builtin", load_scenario(SEED, list(SHORT) + ["structure.input_hold=constant"])),
        (
            "exact",
            load_scenario(
                SEED.parent / "seed_piston_c_structure.yaml",
                list(SHORT) + ["structure.input_hold=constant", "structure.parameters={m: 0.5, h_max: 1.0e-7}"],
            ),
        ),
    ):
        summary = run(scenario, folder / f"{label}.h5", progress=False)
        assert summary.complete, summary.reason
        t, q, force = _history(folder / f"{label}.h5")
        out[label] = (t, q, np.max(np.abs(q - exact_response(t, force))))
    assert out["exact"][2] < 1e-12
    return out


@pytest.mark.parametrize("name", sorted(MAPPINGS))
def test_runs_the_seed_case_within_its_integrators_error(corpus, held_references, tmp_path, name):
    """Against the exact oscillator the gap is the FMU's own integration error (what the gas makes
    of it within a factor 2); against the builtin HHT it is within both integrators' errors."""
    t_e, q_e, _ = held_references["exact"]
    t_b, q_b, own_error_builtin = held_references["builtin"]
    out = tmp_path / f"{name}.h5"
    summary = run(corpus_scenario(corpus[name], name), out, progress=False)
    assert summary.complete, summary.reason
    t, y, force = _history(out)
    assert np.array_equal(t, t_b) and np.array_equal(t, t_e)
    rest = 0.25 if name == "flipped_piston" else 0.0
    own_error = np.max(np.abs((y - rest) - exact_response(t, force)))
    q = TO_PISTON.get(name, lambda x: x)(y)
    assert np.max(np.abs(q_b)) > 1e-3  # the shock has pushed the piston
    to_exact, to_builtin = np.max(np.abs(q - q_e)), np.max(np.abs(q - q_b))
    assert 0.5 * own_error - 1e-12 <= to_exact <= 2.0 * own_error + 1e-12, (to_exact, own_error)
    assert to_builtin <= 2.0 * (own_error + own_error_builtin) + 1e-12, (to_builtin, own_error, own_error_builtin)


def test_the_strict_fmu_runs_to_an_end_time_that_naive_stepping_overshoots(corpus, tmp_path):
    """2.99e-3 s in steps of 1e-5: 298 * 1e-5 + 1e-5 = 0.0029900000000000005 > 2.99e-3, which the
    OpenModelica-like FMU refuses; the master's last step ends exactly on end_time."""
    end, step = 2.99e-3, 1.0e-5
    assert 298 * step + step > end
    summary = run(
        corpus_scenario(corpus["om_oscillator"], "om_oscillator", f"end_time={end}", "fluid.n_particles=100"),
        tmp_path / "strict.h5",
        progress=False,
    )
    assert summary.complete, summary.reason
    assert summary.fmu_calls["structure"]["fmi2DoStep"] == 299


def test_state_saving_is_judged_by_the_declared_flag_not_by_the_return_code(corpus, tmp_path):
    """om_oscillator answers fmi2GetFMUstate with OK (and then fails) but declares the flag false."""
    with pytest.raises(CapabilityError) as info:
        run(
            corpus_scenario(corpus["om_oscillator"], "om_oscillator", "coupling.strategy=implicit"),
            tmp_path / "never.h5",
            progress=False,
        )
    assert "strategy 'implicit' needs canGetAndSetFMUstate=\"true\" but the structure FMU 'om_oscillator'" in str(
        info.value
    )
    assert not (tmp_path / "never.h5").exists()


def test_an_axis_the_other_way_and_an_absolute_position_are_two_keys(corpus, tmp_path):
    """Without them the FMU's absolute position 0.25 m would start the gas's wall 0.25 m away: refused
    before the first step, naming structure.rest_position; with them the three connections are the
    hand-written ones (the mapped run is the parametrised test above: y = 0.25 - q)."""
    name = "flipped_piston"
    mapping = [m for m in MAPPINGS[name] if not m.startswith(("structure.orientation", "structure.rest_position"))]
    scenario = load_scenario(SEED, list(SHORT) + [f"structure.fmu={corpus[name]}", *mapping])
    with pytest.raises(CosimError) as info:
        run(scenario, tmp_path / "default_connections.h5", progress=False)
    text = str(info.value)
    assert (
        "structure output y at the start (the FMU's initial displacement): 0.25 m would start the gas's wall "
        "0.25 m from its configured position" in text
    )
    assert (
        "if 0.25 is where the FMU puts the piston at rest at its tube end (an FMU that outputs an absolute "
        "position), say so: structure.rest_position = 0.25" in text
    )
    by_keys = corpus_scenario(corpus[name], name)
    by_hand = load_scenario(SEED, list(SHORT) + [f"structure.fmu={corpus[name]}", *mapping, FLIPPED_CONNECTIONS])
    assert by_keys.data == by_hand.data


def test_the_guard_bounds_the_displacement_from_the_rest_position(corpus, tmp_path):
    """An absolute position far outside the tube (y_rest = 5 m, the tube 1 m long) is no divergence:
    the guard's max_displacement and the summary's largest displacement count from the rest."""
    name = "flipped_piston"
    summary = run(
        corpus_scenario(
            corpus[name], name, "structure.parameters={mass: 0.5, y_rest: 5.0}", "structure.rest_position=5.0"
        ),
        tmp_path / "far.h5",
        progress=False,
    )
    assert summary.complete, summary.reason
    assert 1e-3 < summary.max_abs_displacement_m < 0.02
    assert np.min(read_results(tmp_path / "far.h5")["interface/displacement"]) > 4.98


@pytest.mark.parametrize(
    "name, expected",
    [
        (
            "win64_only",
            r"win64_only.fmu: binaries for darwin64, win64 only; this machine needs "
            r"binaries/linux64/win64_only.so \(FMI 2.0, x86_64-linux\)",
        ),
        ("me_oscillator", r"me_oscillator.fmu: Model Exchange only: it declares no <CoSimulation> element"),
    ],
)
def test_an_fmu_the_master_cannot_run_is_refused_before_the_run(corpus, tmp_path, name, expected):
    out = tmp_path / "never.h5"
    scenario = load_scenario(SEED, list(SHORT) + [f"structure.fmu={corpus[name]}", *MAPPINGS["chatty_oscillator"]])
    with pytest.raises(CosimError, match=expected):
        build_plan(scenario, build=False)
    with pytest.raises(CosimError, match=expected):
        run(scenario, out, progress=False)
    assert not out.exists()


def test_fmu_logging_is_off_by_default_and_an_error_names_the_fmus_words(corpus, tmp_path):
    """The chatty FMU logs a message of status OK after every step whatever its settings: the
    master keeps them only for messages. A bad mass fails fmi2ExitInitializationMode; the error
    gives the FMU's own error line and its status, not its chatter. That FMU is then freed but
    not terminated (FMI 2.0 after fmi2Error); the healthy fluid is terminated and freed."""
    name = "chatty_oscillator"
    out = tmp_path / "quiet.h5"
    summary = run(corpus_scenario(corpus[name], name), out, progress=False)
    assert summary.complete and "fmu_log" not in summary.extras
    assert not (tmp_path / "quiet.h5.fmu.log").exists()
    with pytest.raises(FMUCallError) as info:
        run(corpus_scenario(corpus[name], name, "structure.parameters={m: -1.0}"), tmp_path / "bad.h5", progress=False)
    text = str(info.value)
    assert text.startswith("FMU 'structure': fmi2ExitInitializationMode returned fmi2Error")
    assert "[fmi2Error] logStatusError: m must be > 0 (got -1)" in text
    assert "logFmi2Call" not in text  # no call trace: that category was not enabled
    with h5py.File(tmp_path / "bad.h5") as f:
        assert not f.attrs["complete"]
        calls = json.loads(f.attrs["fmu_calls"])
    assert "fmi2Terminate" not in calls["structure"] and calls["structure"]["fmi2FreeInstance"] == 1
    assert calls["fluid"]["fmi2Terminate"] == calls["fluid"]["fmi2FreeInstance"] == 1


def test_fmu_log_on_writes_every_message_and_the_setup_fmpy_gives(corpus, tmp_path):
    """output.fmu_log: all turns on every category: the OpenModelica-like FMU's call trace shows
    the experiment as FMPy sets it up: the stop time, and the DefaultExperiment tolerance (1e-6)
    unless structure.tolerance says otherwise; an FMU without one gets none."""
    name = "om_oscillator"
    summary = run(corpus_scenario(corpus[name], name, "output.fmu_log=all"), tmp_path / "log.h5", progress=False)
    log = (tmp_path / "log.h5.fmu.log").read_text().splitlines()
    assert summary.extras["fmu_log"] == {"file": str(tmp_path / "log.h5.fmu.log"), "lines": len(log)}
    assert (
        "structure [fmi2OK] logFmi2Call: fmi2SetupExperiment(toleranceDefined=1, tolerance=9.9999999999999995e-07, "
        "startTime=0, stopTimeDefined=1, stopTime=0.002)" in log
    )
    assert sum("fmi2DoStep(" in line for line in log) == 200
    run(
        corpus_scenario(corpus[name], name, "output.fmu_log=[logFmi2Call]", "structure.tolerance=1e-8"),
        tmp_path / "tol.h5",
        progress=False,
    )
    assert any("toleranceDefined=1, tolerance=1e-08," in line for line in (tmp_path / "tol.h5.fmu.log").open())
    run(
        corpus_scenario(corpus["msl_mass"], "msl_mass", "output.fmu_log=[logFmi2Call]"),
        tmp_path / "none.h5",
        progress=False,
    )
    assert any("toleranceDefined=0," in line for line in (tmp_path / "none.h5.fmu.log").open())


def test_an_unknown_log_category_is_refused_naming_the_declared_ones(corpus, tmp_path):
    with pytest.raises(ScenarioError) as info:
        build_plan(
            corpus_scenario(corpus["om_oscillator"], "om_oscillator", "output.fmu_log=[logEverything]"), build=False
        )
    (problem,) = info.value.problems
    assert problem.startswith("output.fmu_log: 'logEverything' is no log category of the FMUs; allowed: 'all' or")
    assert "the structure FMU 'om_oscillator': logEvents," in problem and "logFmi2Call" in problem


def test_a_results_file_records_the_calls_of_an_interpolating_fmu(project_fmus, tmp_path):
    """c_structure declares canInterpolateInputs: by default the master ramps its force."""
    out = tmp_path / "ramped.h5"
    run(
        load_scenario(SEED.parent / "seed_piston_c_structure.yaml", list(SHORT) + ["structure.input_hold=linear"]),
        out,
        progress=False,
    )
    with h5py.File(out) as f:
        calls = json.loads(f.attrs["fmu_calls"])["structure"]
    assert calls["fmi2SetRealInputDerivatives"] == calls["fmi2DoStep"] == 200


def test_cli_fmu_log_turns_logging_on_with_categories(corpus, tmp_path):
    from cosim.cli import main

    scenario = tmp_path / "om.yaml"
    overrides = [arg for o in corpus_scenario_overrides(corpus, "om_oscillator") for arg in ("--set", o)]
    scenario.write_text(SEED.read_text())
    out = tmp_path / "cli.h5"
    assert main(["run", str(scenario), *overrides, "-o", str(out), "-q", "--fmu-log", "logFmi2Call"]) == 0
    lines = (tmp_path / "cli.h5.fmu.log").read_text().splitlines()
    assert lines and all(line.startswith("structure [fmi2OK] logFmi2Call: ") for line in lines)


def corpus_scenario_overrides(corpus, name):
    return list(SHORT) + [f"structure.fmu={corpus[name]}", *MAPPINGS[name]]
