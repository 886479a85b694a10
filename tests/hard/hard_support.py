"""What every hard case asserts, and how a case is run (a uniquely named module: tests/ has no packages).

Each hard case (``scenarios/hard/*.yaml``) must finish with finite fields; keep the gas's density,
pressure and energy positive (every particle at every snapshot, the smallest values at every
recorded step, and the wall pressure the fluid FMU reports); keep every particle between the
piston and the far wall (at every recorded step from the fluid FMU's ``particles_outside`` and
``max_penetration``, and at every snapshot); keep the piston displacement within the bound its
physics gives; and close the energy balance of :mod:`cosim.energy_balance`.

Energy balance tolerance: ``BALANCE_TOLERANCE`` = 2 % of the gross work of the gas on the piston.
Why 2 %: the balance error is exactly the sum of five measured terms. The coupling's own
(interface energy, ambient mismatch) are O(rtol) for a converged implicit step and O(H^2) for
explicit staggering with the second-order predictor (measured below 1e-4 of the gross work in
every stable case); the SPH and HHT time integration errors are below 1e-3. The largest term is the
wall-work mismatch, the difference between the energy the gas receives from its wall and the work
of the wall pressure the fluid FMU reports; the fluid package states that consistency to 2 %
(``tests/fluid/test_walls.py``: the work of the extrapolated wall pressure equals the wall's work on
the gas within 2 %). The balance cannot be closer than that, and should not be further off.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.master import run
from cosim.results import read_results
from cosim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
HARD = ROOT / "scenarios" / "hard"
BALANCE_TOLERANCE = 0.02
#: the coupling's own share of the balance (interface energy and ambient mismatch), per strategy
COUPLING_TOLERANCE = {"implicit": 1e-6, "serial_staggered": 1e-3}
#: the SPH integrator's own error (SSP-RK2 at Courant 0.3), relative to the gross wall work
FLUID_INTEGRATION_TOLERANCE = 1e-3


def run_case(name, out_dir, *overrides, extra_parameters=None):
    """Run ``scenarios/hard/<name>.yaml`` with overrides; ``(summary, results, scenario)``."""
    scenario = load_scenario(HARD / f"{name}.yaml", list(overrides))
    out = Path(out_dir) / f"{name}.h5"
    summary = run(scenario, out, overwrite=True, progress=False, extra_parameters=extra_parameters)
    return summary, read_results(out), scenario


def assert_finished_and_finite(summary, res):
    assert summary.complete, summary.reason
    assert summary.steps_done == summary.steps_planned
    for path, data in res.items():
        if path != "attrs" and not path.startswith("strategy/history"):
            assert np.all(np.isfinite(data)), f"{path} is not finite"


def positivity_problems(res) -> list[str]:
    """Where density, pressure or energy is not positive (empty when all are)."""
    problems = []
    for name in ("min_density", "min_pressure", "min_energy"):
        series = res[f"diagnostics/fluid/{name}"]
        if not np.all(series > 0):
            k = int(np.argmin(series))
            problems.append(f"{name} = {series[k]:.4g} at t = {res['diagnostics/fluid/time'][k]:.4g} s")
    for name in ("rho", "p", "e"):
        if not np.all(res[f"fluid/{name}"] > 0):
            problems.append(f"snapshot {name} min {res[f'fluid/{name}'].min():.4g}")
    pressure = res["interface/pressure"]
    if not np.all(pressure > 0):
        k = int(np.argmin(pressure))
        problems.append(f"wall pressure = {pressure[k]:.4g} Pa at t = {res['interface/time'][k]:.4g} s")
    return problems


def assert_positive(res):
    problems = positivity_problems(res)
    assert not problems, "; ".join(problems)


def assert_impermeable(res, scenario):
    """Every particle strictly between the piston face (where the fluid was told it is) and the far wall.

    At every recorded step from the fluid FMU's ``particles_outside`` and ``max_penetration``
    outputs (every particle, every wall), and at every snapshot from the particle positions.
    """
    outside, depth = res["diagnostics/fluid/particles_outside"], res["diagnostics/fluid/max_penetration"]
    t_rec = res["diagnostics/fluid/time"]
    assert outside.size == t_rec.size >= 2
    behind = np.flatnonzero(outside > 0)
    assert behind.size == 0, (
        f"{int(outside[behind[0]])} particles beyond a wall at t = {t_rec[behind[0]]:.4g} s "
        f"(deepest {depth[behind[0]]:.3g} m)"
    )
    assert np.all(depth == 0.0), f"largest penetration {depth.max():.3g} m"
    x_left, x_right = scenario.fluid.x_left, scenario.fluid.x_right
    t_snap, x = res["fluid/time"], res["fluid/x"]
    assert t_snap.size >= 2 and x.shape[0] == t_snap.size
    wall = np.interp(t_snap, res["interface/time"], res["interface/fluid_displacement"])
    assert scenario.fluid.piston_end == "left"
    gap_piston = x.min(axis=1) - (x_left + wall)
    gap_wall = x_right - x.max(axis=1)
    assert np.all(gap_piston > 0), f"a particle behind the piston: gaps {gap_piston}"
    assert np.all(gap_wall > 0), f"a particle behind the far wall: gaps {gap_wall}"


def assert_ordered(res):
    """No particle passed another (in 1D the flow map of the gas is monotone)."""
    passed = [
        (float(t), int(i))
        for t, row in zip(res["fluid/time"], np.diff(res["fluid/x"], axis=1))
        for i in np.flatnonzero(row <= 0)
    ]
    assert not passed, f"particles i + 1 at or behind particle i at (t, i): {passed[:5]}"


def assert_bounded(res, low, high):
    q = res["interface/displacement"]
    assert low <= q.min() and q.max() <= high, (q.min(), q.max(), low, high)


def balance_problems(summary, strategy) -> list[str]:
    """The energy balance against BALANCE_TOLERANCE and each term against its own bound."""
    balance = summary.extras["energy_balance"]
    assert "not_available" not in balance, balance
    scale = balance["scale_J"]
    assert scale > 0
    terms = balance["contributors_max_abs_J"]
    problems = []
    if balance["relative_error"] > BALANCE_TOLERANCE:
        problems.append(
            f"balance error {balance['relative_error']:.3g} of the gross wall work {scale:.4g} J "
            f"(allowed {BALANCE_TOLERANCE}); terms / gross work: "
            + ", ".join(f"{k} {v / scale:.2g}" for k, v in terms.items())
        )
    coupling = (terms["interface_energy"] + terms["ambient_mismatch"]) / scale
    if coupling > COUPLING_TOLERANCE[strategy]:
        problems.append(f"coupling terms {coupling:.3g} (allowed {COUPLING_TOLERANCE[strategy]})")
    if terms["fluid_time_integration"] / scale > FLUID_INTEGRATION_TOLERANCE:
        problems.append(
            f"fluid time integration {terms['fluid_time_integration'] / scale:.3g} "
            f"(allowed {FLUID_INTEGRATION_TOLERANCE})"
        )
    return problems


def assert_energy_balance(summary, strategy):
    problems = balance_problems(summary, strategy)
    assert not problems, "; ".join(problems)
