"""Fused compiled passes equal the separate kernels they replace, up to round-off."""

import numpy as np
import pytest
from fluid_test_support import fig7_config

from fluid import KERNELS, SPHSolver, WallPath
from fluid.core_kernels import equation_of_state, pressure_and_artificial_viscosity, pressure_force, self_kernel_unit
from fluid.effect_kernels import artificial_viscosity
from fluid.energy import ENERGY_EQUATIONS

PAIR_RULES = {"arithmetic": 0, "eq25": 1, "harmonic": 2}

#: the measured set with a floor on the smoothing length
H_FLOOR_EFFECTS = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {"min_ratio": 0.9},
}


def piston_solver(**overrides):
    """Fig. 7 tube with the piston pushed in: a shock, compressive pairs and wall ghosts."""
    solver = SPHSolver(fig7_config(300, left_wall="moving", **overrides))
    solver.advance(2e-4, left=WallPath.linear(0.0, 2e-4, 0.0, 4e-3, 0.0, 40.0))
    return solver


@pytest.mark.parametrize("energy", sorted(ENERGY_EQUATIONS))
@pytest.mark.parametrize("rule", sorted(PAIR_RULES))
def test_pressure_with_viscosity_equals_the_two_kernels(rule, energy):
    own_share = ENERGY_EQUATIONS[energy].OWN_SHARE
    h_factor = 2.6 if rule == "eq25" else 1.3
    solver = piston_solver(pair_h=rule, h_factor=h_factor)
    ws, p = solver._ws, solver._ws.pairs
    assert ws.n_total > ws.n_real  # ghosts take part
    a, b, phi_factor = 1.2, 0.8, 0.1
    results = []
    for fused in (True, False):
        acc, dedt, signal = np.zeros_like(ws.acc), np.zeros_like(ws.dedt), ws.c.copy()
        force, power = np.zeros(2), np.zeros(2)
        ea, eb = np.full(p.count, np.nan), np.full(p.count, np.nan)  # set by the pressure term
        if fused:
            pressure_and_artificial_viscosity(
                acc,
                dedt,
                signal,
                ws.m,
                ws.v,
                ws.rho,
                ws.c,
                ws.h,
                ws.p_over_rho2,
                own_share,
                ws.n_real,
                p.i,
                p.j,
                p.dx,
                p.gw,
                p.count,
                PAIR_RULES[rule],
                a,
                b,
                phi_factor,
                ws.ghost_side,
                force,
                power,
                ea,
                eb,
            )
        else:
            pressure_force(
                acc,
                dedt,
                ws.m,
                ws.v,
                ws.p_over_rho2,
                own_share,
                ws.n_real,
                p.i,
                p.j,
                p.gw,
                p.count,
                ws.ghost_side,
                force,
                power,
                ea,
                eb,
            )
            artificial_viscosity(
                acc,
                dedt,
                signal,
                ws.m,
                ws.v,
                ws.rho,
                ws.c,
                ws.h,
                ws.n_real,
                p.i,
                p.j,
                p.dx,
                p.gw,
                p.count,
                PAIR_RULES[rule],
                a,
                b,
                phi_factor,
                ws.ghost_side,
                force,
                power,
                ea,
                eb,
            )
        results.append((acc[: ws.n_real], dedt[: ws.n_real], signal[: ws.n_real], force, power, ea, eb))
        # the energy coefficients are the rates: de_i/dt = sum over i's pairs of ea (v_i - v_j)
        rates = np.zeros(ws.n_real)
        vij = ws.v[p.i[: p.count]] - ws.v[p.j[: p.count]]
        real = p.j[: p.count] < ws.n_real
        np.add.at(rates, p.i[: p.count], ea * vij)
        np.add.at(rates, p.j[: p.count][real], (eb * vij)[real])
        assert np.allclose(rates, dedt[: ws.n_real], rtol=1e-12, atol=1e-12 * np.abs(dedt[: ws.n_real]).max())
    for fused, separate in zip(*results):
        assert np.allclose(fused, separate, rtol=1e-12, atol=1e-12 * np.abs(separate).max())
    assert np.any(results[0][2] > ws.c[: ws.n_real])  # the viscosity raised some signal speeds
    assert results[0][3][0] != 0.0  # and the piston felt a force


def test_solver_fuses_only_when_the_viscosity_is_the_first_rate_effect():
    fused = piston_solver(
        effects={
            "artificial_viscosity": {},
            "wall_repulsion": {},
            "mirror_particles": {},
            "variable_smoothing_length": {},
        }
    )
    separate = piston_solver(
        effects={
            "wall_repulsion": {},
            "artificial_viscosity": {},
            "mirror_particles": {},
            "variable_smoothing_length": {},
        }
    )
    assert "pressure+artificial_viscosity" in fused.diagnostics()["seconds"]
    assert "pressure" in separate.diagnostics()["seconds"]
    counts = fused.diagnostics()["evaluations"]
    # one each per stage; the search also runs for the particle set at set-up and after advance
    assert counts["pressure"] == counts["artificial_viscosity"] == counts["neighbour_search"] - 2
    # the repulsion commutes with the viscosity (sums and maxima), so the runs agree to round-off
    a, b = fused.fields(), separate.fields()
    assert fused.steps == separate.steps
    for key in a:
        assert np.allclose(a[key], b[key], rtol=0, atol=1e-11 * np.abs(b[key]).max()), key


def test_equation_of_state_and_ghost_energies():
    rho = np.array([1.0, 2.0, 0.5, 2.0, 1.0])  # ghosts have their sources' density
    e = np.array([2.5, 1.0, -1.0, 7.0, 7.0])  # one non-physical e < 0; two ghosts after 3 reals
    ghost_src = np.array([1, 0])
    p, c, signal, p_over_rho2 = (np.full(5, np.nan) for _ in range(4))
    equation_of_state(rho, e, 1.4, ghost_src, 3, 5, p, c, signal, p_over_rho2)
    assert np.array_equal(e[3:], [1.0, 2.5])
    expected_p = (1.4 - 1.0) * rho * e
    assert np.array_equal(p, expected_p)
    assert np.allclose(c, np.sqrt(1.4 * np.maximum(expected_p, 0.0) / rho), rtol=1e-15)
    assert c[2] == 0.0 and np.array_equal(signal, c)
    assert np.allclose(p_over_rho2, expected_p / rho**2, rtol=1e-15)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_the_self_term_is_the_unit_kernel_over_h(name):
    # the summation density's self term uses W(0, h) = W(0, 1) / h, one evaluation per stage
    kernel = KERNELS[name]
    h = np.geomspace(1e-6, 10.0, 50)
    w0, _ = kernel.evaluate(np.zeros_like(h), h)
    assert np.allclose(self_kernel_unit(kernel.KERNEL_ID) / h, w0, rtol=4e-16, atol=0)


WITH_REPULSION = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {},
    "wall_repulsion": {},
}


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"effects": WITH_REPULSION},
        {"pair_h": "eq25", "h_factor": 2.6},
        {"kernel": "quartic"},
        {"effects": H_FLOOR_EFFECTS},
    ],
    ids=["default", "repulsion-after", "eq25", "quartic", "h-floor"],
)
def test_the_fused_stage_gives_the_separate_calls_results_bit_for_bit(overrides):
    solvers = [piston_solver(**overrides)]
    separate = SPHSolver(fig7_config(300, left_wall="moving", **overrides))
    assert separate._fused_stage is not None
    separate._fused_stage = None  # every stage by the separate calls
    separate.advance(2e-4, left=WallPath.linear(0.0, 2e-4, 0.0, 4e-3, 0.0, 40.0))
    solvers.append(separate)
    fused_run, separate_run = (s.diagnostics() for s in solvers)
    key = solvers[0]._fused_stage.key
    # most stages fused (the others searched again: the separate calls), none without a count
    assert fused_run["evaluations"] == separate_run["evaluations"]
    assert key in fused_run["seconds"] and key not in separate_run["seconds"]
    assert solvers[0].steps == separate.steps > 50
    for name, values in solvers[0].fields().items():
        assert np.array_equal(values, separate.fields()[name]), name
    assert fused_run["wall_work_left"] == separate_run["wall_work_left"]


@pytest.mark.parametrize(
    "overrides",
    [
        {"density": "normalised"},
        {"density": "continuity"},
        {"effects": {"mirror_particles": {}, "variable_smoothing_length": {}}},
        {"effects": {"wall_repulsion": {}, "artificial_viscosity": {}, "mirror_particles": {}}},
    ],
    ids=["normalised", "continuity", "no-viscosity", "viscosity-not-first"],
)
def test_the_fused_stage_applies_only_to_the_usual_components(overrides):
    assert SPHSolver(fig7_config(100, **overrides))._fused_stage is None


def test_the_smoothing_length_floor_holds_behind_a_shock():
    """With ``min_ratio`` the compressed gas keeps h >= min_ratio h0; without it, h falls below."""
    free_effects = {**H_FLOOR_EFFECTS, "variable_smoothing_length": {}}
    floored, free = (piston_solver(effects=effects) for effects in (H_FLOOR_EFFECTS, free_effects))
    ratio = {name: s.fields()["h"] / s._ws.h0[: s._ws.n_real] for name, s in (("floored", floored), ("free", free))}
    assert ratio["free"].min() < 0.9  # the piston's shock compresses the gas enough to matter
    assert ratio["floored"].min() >= 0.9 * (1 - 1e-12)
