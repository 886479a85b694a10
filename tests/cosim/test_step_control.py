"""The adaptive coupling step (``coupling.step_control``): its checks, its grid, and runs of every
strategy against the exact coupled solution of the stand-in FMUs."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from cosim_testing import SEED, rigid, seed
from test_coupling_error import GAS, KNOWN, OPTIONS
from test_master_exact import END, max_error, standin_run

from cosim.api import simulate
from cosim.errors import CapabilityError, ScenarioError
from cosim.plan.build import _check_capabilities
from cosim.step_control import EVENT_SHARE, StepController, StepErrors
from cosim.strategies import COUPLED, STRATEGIES
from cosim.time_grid import AdaptiveGrid


def control(tolerance, absolute=0.0, min_step=1e-7, max_step=1e-3):
    return (
        f"coupling.step_control={{tolerance: {tolerance!r}, absolute: {absolute!r}, min_step: {min_step!r}, "
        f"max_step: {max_step!r}}}"
    )


@pytest.mark.parametrize(
    "overrides,key,text",
    [
        ((control(0.0),), "coupling.step_control.tolerance", "out of range"),
        (
            ("coupling.step_control={min_step: 1.0e-7}",),
            "coupling.step_control",
            "sets no tolerance; allowed: tolerance (the displacement error), energy_tolerance (the interface "
            "energy), or both",
        ),
        (("coupling.step_control={energy_tolerance: 0.0}",), "coupling.step_control.energy_tolerance", "out of range"),
        (
            ("coupling.step_control={tolerance: 1.0e-3, energy_absolute: 1.0}",),
            "coupling.step_control.energy_absolute",
            "1.0 is given without energy_tolerance; allowed: energy_absolute only with energy_tolerance",
        ),
        (
            ("coupling.step_control={energy_tolerance: 1.0e-3, absolute: 1.0e-6}",),
            "coupling.step_control.absolute",
            "1e-06 is given without tolerance; allowed: absolute only with tolerance",
        ),
        ((control(1e-3, min_step=1e-4, max_step=1e-5),), "coupling.step_control.min_step", "min_step <= max_step"),
        ((control(1e-3, min_step=2e-5, max_step=1e-4),), "coupling.step", "outside coupling.step_control's bounds"),
        ((control(1e-3), "coupling.mode=one_way"), "coupling.step_control", "coupling.mode is 'one_way'"),
    ],
)
def test_bad_settings_are_refused_before_anything_runs(overrides, key, text):
    with pytest.raises(ScenarioError) as info:
        seed(*overrides)
    assert any(p.startswith(f"{key}:") and text in p for p in info.value.problems), info.value.problems


def test_a_rigid_tube_has_nothing_to_control():
    with pytest.raises(ScenarioError) as info:
        rigid(control(1e-3, max_step=1e-3))
    assert any(p.startswith("coupling.step_control:") and "no tube end is a piston" in p for p in info.value.problems)


def test_fmus_refusing_variable_steps_are_refused():
    def side(label, flags):
        fmu = SimpleNamespace(
            capabilities=flags,
            name=f"{label}_fmu",
            path=SimpleNamespace(name=f"{label}.fmu"),
            flag_name=lambda flag: flag,
        )
        return SimpleNamespace(label=label, fmu=fmu)

    sides = [side("fluid", {"canHandleVariableCommunicationStepSize": True}), side("structure", {})]
    strategy = STRATEGIES["serial_staggered"]()
    _check_capabilities(strategy, sides)  # a fixed step: fine
    with pytest.raises(
        CapabilityError,
        match=r"coupling.step_control needs canHandleVariableCommunicationStepSize=\"true\" but the "
        r"structure FMU 'structure_fmu' \(structure.fmu\) declares it false",
    ):
        _check_capabilities(strategy, sides, step_control=True)


def test_adaptive_grid_lands_on_the_stop_time_without_a_sliver():
    grid = AdaptiveGrid(0.0, 1e-3, min_step=1e-6, max_step=1e-4)
    while not grid.finished:
        grid.advance(3.3e-5)
    ticks = np.array(grid.ticks)
    assert ticks[-1] == 1e-3 and np.all(np.diff(ticks) >= 1e-6)
    assert all(t + h == t1 for t, h, t1 in zip(grid.ticks, grid.steps, grid.ticks[1:]))
    subs = grid.sub_steps(3, 3)
    assert subs[0][0] == grid.time(3) and subs[-1][0] + subs[-1][1] == grid.time(4)


SETTINGS = {
    "tolerance": 1e-3,
    "absolute": 0.0,
    "energy_tolerance": None,
    "energy_absolute": 0.0,
    "min_step": 1e-7,
    "max_step": 1e-3,
    "safety": 0.9,
}


def test_controller_shrinks_on_a_large_error_and_grows_on_none():
    controller = StepController(SETTINGS, 0.0, 1.0)
    ratio = controller.ratio(1e-5, StepErrors(local=1.0, displacement=1.0))  # budget 1e-3 * 1e-5
    assert ratio == pytest.approx(1e8)
    assert controller.smaller(1e-5, ratio) == pytest.approx(1e-5 / 5)
    assert controller.accept(1e-5, ratio) == pytest.approx(1e-5 / 5) and controller.over_tolerance == 1
    assert controller.ratio(1e-5, StepErrors(displacement=1.0)) == 0.0
    assert controller.accept(1e-5, 0.0) == pytest.approx(5e-5)
    state = controller.state()
    controller.accept(1e-5, 0.5)
    controller.set_state(state)
    assert controller.state() == state and len(controller.steps) == 2


def test_each_criterion_against_its_own_budget():
    """The displacement amplitude per unit step, an unresolved change against a share of the whole
    tolerance, the interface energy per unit step against the work exchanged; the largest ratio."""
    both = dict(SETTINGS, energy_tolerance=1e-2, energy_absolute=1e-3)
    h, scale = 1e-4, 0.5  # a step of 1e-4 of the run
    allowed = 1e-3 * scale
    cases = [
        (StepErrors(local=2 * allowed * h, displacement=scale), 2.0),
        (StepErrors(unresolved=3 * EVENT_SHARE * allowed, displacement=scale), 3.0),
        (StepErrors(energy=-4 * (1e-2 * 10.0 + 1e-3) * h, exchanged=10.0, displacement=scale), 4.0),
    ]
    for errors, expected in cases:
        assert StepController(both, 0.0, 1.0).ratio(h, errors) == pytest.approx(expected)
    energy_only = dict(both, tolerance=None)
    assert StepController(energy_only, 0.0, 1.0).ratio(h, cases[0][0]) == 0.0  # the displacement is not its
    assert StepController(SETTINGS, 0.0, 1.0).ratio(h, cases[2][0]) == 0.0  # nor the energy this one's
    energy = 4 * (1e-2 * 10.0 + 1e-3) * h
    combined = StepErrors(local=2 * allowed * h, energy=energy, exchanged=10.0, displacement=scale)
    assert StepController(both, 0.0, 1.0).ratio(h, combined) == pytest.approx(4.0)


@pytest.mark.slow
@pytest.mark.parametrize("structure,rollback", [("oscillator", True), ("oscillator_nostate", False)])
def test_achieved_error_follows_the_tolerance(standins, tmp_path, structure, rollback):
    """Explicit staggering without a predictor: the achieved error within a factor 3 of the
    tolerance, steps over their share rejected and redone where both FMUs can save their state."""
    achieved = []
    for tolerance in (1e-3, 1e-4):
        summary, res = standin_run(
            standins,
            tmp_path,
            "coupling.predictor=none",
            "coupling.step=1e-5",
            GAS,
            KNOWN,
            control(tolerance, absolute=tolerance * 1e-2),
            structure=structure,
        )
        scale = np.max(np.abs(res["interface/displacement"]))
        achieved.append(max_error(res) / (tolerance * scale + tolerance * 1e-2))
        assert res["interface/time"][-1] == END and summary.complete
        steps = res["step_control/step"]
        assert steps.size == summary.steps_done and steps.min() < steps.max()
        assert np.sum(steps) == pytest.approx(END)
        report = summary.extras["step_control"]
        assert report["rollback"] is rollback
        if rollback:
            assert report["rejected"] == res["step_control/rejected"].sum() > 0
            assert report["over_tolerance"] == 0 and np.all(res["step_control/error_ratio"] <= 1.0)
            assert "rejected and redone from the FMUs' saved state" in summary.text()
        else:
            assert report["rejected"] == 0 and report["over_tolerance"] > 0
            assert (
                "forward adaptation only, no rollback: the structure FMU 'exact_oscillator' declares "
                'canGetAndSetFMUstate="false"' in summary.text()
            )
    assert all(1 / 3 <= a <= 1.0 for a in achieved), achieved


@pytest.mark.parametrize("name", COUPLED)
def test_every_strategy_runs_within_the_tolerance(standins, tmp_path, name):
    summary, res = standin_run(
        standins,
        tmp_path,
        f"coupling.strategy={name}",
        "coupling.step=1e-5",
        GAS,
        KNOWN,
        *OPTIONS[name],
        control(1e-3, absolute=1e-5),
    )
    scale = np.max(np.abs(res["interface/displacement"]))
    assert max_error(res) <= 3 * (1e-3 * scale + 1e-5)
    assert summary.extras["step_control"]["steps"] == summary.steps_done
    assert math.isclose(res["interface/time"][-1], END, rel_tol=0, abs_tol=0)


def test_without_an_estimate_the_plan_refuses_it(standins, tmp_path):
    with pytest.raises(ScenarioError) as info:
        standin_run(standins, tmp_path, "coupling.step=1e-5", GAS, control(1e-3), name="never.h5")
    assert any(
        "coupling.step_control.tolerance: the displacement criterion needs the coupling error estimate" in p
        and "structure.parameter_names.stiffness" in p
        and "energy_tolerance alone" in p
        for p in info.value.problems
    )
    assert not (tmp_path / "never.h5").exists()


def test_energy_alone_needs_no_model_of_the_structure(standins, tmp_path):
    """Without the structure's parameters there is no displacement estimate, but the energy
    criterion needs none: the largest interface energy follows its tolerance of the work exchanged."""
    achieved = []
    for tolerance in (1e-3, 1e-4):
        summary, res = standin_run(
            standins,
            tmp_path,
            "coupling.predictor=second_order",
            "coupling.step=1e-5",
            GAS,
            f"coupling.step_control={{energy_tolerance: {tolerance!r}, energy_absolute: {tolerance * 1e-2!r}, "
            "min_step: 1.0e-9, max_step: 1.0e-3}",
        )
        assert summary.complete and "coupling error not estimated" in summary.text()
        report = summary.extras["step_control"]
        assert report["rejected"] > 0 and report["over_tolerance"] == 0
        energy = np.max(np.abs(res["energy/interface_energy"]))
        achieved.append(energy / (tolerance * report["work_exchanged_J"] + tolerance * 1e-2))
    assert all(1 / 3 <= a <= 1.5 for a in achieved), achieved


def test_on_sph_the_step_follows_the_shock_and_not_the_noise():
    """The seed case (200 particles, 1.5 ms): the step stays far above the 0.3 us the SPH wall
    pressure's noise drove it to when the raw second difference of the force was the error, few
    steps are rejected, and the smallest step is where the shock reaches the piston."""
    result = simulate(
        SEED,
        {
            "end_time": 1.5e-3,
            "fluid.n_particles": 200,
            "output.snapshot_times": [],
            "coupling.step_control": {"tolerance": 1e-3, "absolute": 1e-5, "min_step": 1e-8, "max_step": 1e-4},
        },
    )
    t, h, rejected = (result[f"step_control/{c}"] for c in ("time", "step", "rejected"))
    assert np.median(h) > 5e-6 and rejected.sum() < h.size / 4, (np.median(h), rejected.sum(), h.size)
    time, force = result["interface/time"], result["interface/force"]
    arrival = time[np.argmax(np.abs(np.diff(force)) / np.diff(time))]
    before = h[t < arrival - 1e-4]
    assert abs(t[np.argmin(h)] - arrival) < 5e-5 and h.min() < 0.2 * before.max(), (h.min(), before.max())


TABLE_ROWS = {
    "CSS, no predictor, with rollback": ("coupling.predictor=none", "oscillator", "displacement"),
    "CSS, no predictor, forward only": ("coupling.predictor=none", "oscillator_nostate", "displacement"),
    "CSS, 2nd-order predictor, with rollback": ("coupling.predictor=second_order", "oscillator", "displacement"),
    "CSS, 2nd-order predictor, forward only": ("coupling.predictor=second_order", "oscillator_nostate", "displacement"),
    "CSS, no predictor, energy, with rollback": ("coupling.predictor=none", "oscillator", "energy"),
    "CSS, 2nd-order predictor, energy, with rollback": ("coupling.predictor=second_order", "oscillator", "energy"),
}
TABLE_TOLERANCES = (1e-2, 1e-3, 1e-4, 1e-5)


@pytest.mark.slow
def test_the_tolerance_table_of_the_stand_in_case(standins, tmp_path, capsys):
    """The table of docs/explanation/coupling_error.md: the achieved error over the tolerance (the
    largest true displacement error over tolerance x max |q| + absolute; the largest interface
    energy over energy_tolerance x the work exchanged + energy_absolute), and the steps taken.
    Without a predictor the displacement tolerance is met within a factor 3 below it at every
    tolerance, the energy tolerance within a factor 3 either side."""
    lines = ["| strategy, FMUs, criterion | " + " | ".join(f"tolerance {t:g}" for t in TABLE_TOLERANCES) + " |"]
    lines.append("|---" * (len(TABLE_TOLERANCES) + 1) + "|")
    achieved = {}
    for row, (predictor, structure, criterion) in TABLE_ROWS.items():
        cells = []
        for tolerance in TABLE_TOLERANCES:
            if criterion == "energy" and predictor.endswith("none") and tolerance < 1e-4:
                cells.append("—")  # first order: ~1e6 steps
                continue
            if criterion == "displacement":
                setting, extra = control(tolerance, absolute=tolerance * 1e-2), (KNOWN,)
            else:
                setting = (
                    f"coupling.step_control={{energy_tolerance: {tolerance!r}, energy_absolute: "
                    f"{tolerance * 1e-2!r}, min_step: 1.0e-9, max_step: 1.0e-3}}"
                )
                extra = ()
            summary, res = standin_run(
                standins, tmp_path, predictor, "coupling.step=1e-5", GAS, *extra, setting, structure=structure
            )
            if criterion == "displacement":
                scale = np.max(np.abs(res["interface/displacement"]))
                ratio = max_error(res) / (tolerance * scale + tolerance * 1e-2)
            else:
                work = summary.extras["step_control"]["work_exchanged_J"]
                ratio = np.max(np.abs(res["energy/interface_energy"])) / (tolerance * work + tolerance * 1e-2)
            achieved[row, tolerance] = ratio
            cells.append(f"{ratio:.2f} ({summary.steps_done})")
        lines.append(f"| {row}: achieved (steps) | " + " | ".join(cells) + " |")
    with capsys.disabled():
        print("\n" + "\n".join(lines))
    for tolerance in TABLE_TOLERANCES[1:]:
        assert 1 / 3 <= achieved["CSS, no predictor, with rollback", tolerance] <= 1.0
    for row in (r for r in TABLE_ROWS if "energy" in r):
        assert all(1 / 3 <= achieved[row, t] <= 3.0 for t in TABLE_TOLERANCES[1:] if (row, t) in achieved), achieved
