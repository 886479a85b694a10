"""The two new fluid effects against exact answers: heat conduction and the body force."""

import numpy as np
import pytest
from scene_testing import SEED_EFFECTS, column_config, isothermal_column

from fluid import EFFECTS, FluidConfig, GasRegion, SimulationError, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock

CONDUCTION = {**SEED_EFFECTS, "heat_conduction": {}}


def piston_run(n, effects, t_end=0.2):
    """A piston moving at 0.5 into gas at rest (rho = p = 1), the README's wall-heating case."""
    solver = SPHSolver(
        FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=n, left_wall="moving", effects=effects)
    )
    solver.advance(t_end, left=WallPath.linear(0.0, t_end, 0.0, 0.5 * t_end, 0.5, 0.5))
    return solver


def test_heat_conduction_leaves_a_uniform_gas_at_rest_bit_identical():
    config = dict(regions=(GasRegion(0.0, 1.0, 1.2, 0.0, 1e5),), n_particles=100, left_wall="moving")
    runs = []
    for effects in (SEED_EFFECTS, CONDUCTION):
        solver = SPHSolver(FluidConfig(**config, effects=effects))
        solver.advance(1e-3, left=WallPath.at_rest(0.0, 1e-3, 0.0))
        runs.append(solver)
    for key in ("x", "u", "e", "rho"):
        assert np.array_equal(runs[0].fields()[key], runs[1].fields()[key])
    assert runs[1].diagnostics()["evaluations"]["heat_conduction"] > 0


def test_heat_conduction_lowers_wall_heating_and_acts_only_near_the_piston():
    exact = piston_shock(GasState(1.0, 0.0, 1.0), 0.5, gamma=1.4, gas_side="right")
    e_exact = exact.behind.p / (0.4 * exact.behind.rho)
    plain, conducting = piston_run(200, SEED_EFFECTS), piston_run(200, CONDUCTION)
    f0, f1 = plain.fields(), conducting.fields()
    overshoot0, overshoot1 = f0["e"][0] / e_exact - 1.0, f1["e"][0] / e_exact - 1.0
    assert overshoot0 > 0.03  # the README's wall heating: e 3.5 % too high next to the piston
    assert overshoot1 < 0.75 * overshoot0  # measured: 2.2 % with alpha = 1
    # the gas well ahead of the shock (beyond the kernel tails of its precursor) is unchanged but for
    # round-off: the runs differ there by no more than the gas at rest drifts in either run (the
    # round-off of the pressure sums over a different sequence of time steps; measured 1.0e-13 drift,
    # 1.1e-13 difference)
    ahead = f0["x"] > exact.speed * 0.2 + 0.2
    assert ahead.sum() > 50
    e_rest = 1.0 / (0.4 * 1.0)  # p / ((gamma - 1) rho) of the gas at rest
    drift = max(np.max(np.abs(f["e"][ahead] / e_rest - 1.0)) for f in (f0, f1))
    assert drift < 1e-12
    assert np.max(np.abs(f1["e"][ahead] / f0["e"][ahead] - 1.0)) <= 2.0 * drift
    # next to the piston is where it changed: the first particle's e by more than 1 %
    assert abs(f1["e"][0] / f0["e"][0] - 1.0) > 1e-2
    # conduction moves internal energy between particles, it creates none
    d0, d1 = plain.diagnostics(), conducting.diagnostics()
    assert abs((d1["total_energy"] - d1["wall_work_left"]) / (d0["total_energy"] - d0["wall_work_left"]) - 1) < 1e-4


def rates_of(effects, e_factor, v):
    """de/dt of every real particle for a given rough state (one right-hand side, nothing advanced)."""
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=80, effects=effects))
    ws = solver._ws
    n = ws.n_real
    ws.e[:n] *= e_factor
    ws.v[:n] = v
    solver._particle_set()
    solver._rates()
    return ws.m[:n].copy(), ws.dedt[:n].copy()


def test_heat_conduction_exchanges_energy_in_pairs_including_across_the_walls():
    # a rough e profile in a closed tube, particles approaching both walls: the conduction rates
    # (with the mirror ghosts of both walls) sum to zero over the particles, weighted by mass
    rng = np.random.default_rng(3)
    e_factor = 1.0 + 0.3 * rng.random(80)
    x = (np.arange(80) + 0.5) / 80
    v = np.where(x < 0.5, -0.3, 0.3) + 0.1 * rng.standard_normal(80)
    m, plain = rates_of({"mirror_particles": {}}, e_factor, v)
    _, conducting = rates_of({"mirror_particles": {}, "heat_conduction": {"alpha_pressure": 1.0}}, e_factor, v)
    conduction = conducting - plain
    assert np.max(np.abs(conduction)) > 1e-2
    assert abs(np.dot(m, conduction)) < 1e-12 * np.dot(m, np.abs(conduction))
    assert "heat_conduction" in EFFECTS


def test_a_zero_body_force_changes_nothing():
    config = dict(regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=200)
    runs = []
    for effects in (SEED_EFFECTS, {**SEED_EFFECTS, "body_force": {"g": 0.0}}):
        solver = SPHSolver(FluidConfig(**config, effects=effects))
        solver.advance(0.05)
        runs.append(solver.fields())
    for key in ("x", "u", "e", "rho"):
        assert np.array_equal(runs[0][key], runs[1][key])


def test_isothermal_column_at_rest_keeps_the_exact_hydrostatic_profile():
    # g L / c_T^2 = 0.5: the density falls by e^-0.5 from the bottom (x = 0) to the top
    g, n = -0.5, 200
    _, k = isothermal_column(n, g)
    held = SPHSolver(column_config(n, g, {**SEED_EFFECTS, "body_force": {"g": g}}))
    held.advance(1.5)  # about two sound crossings
    f = held.fields()
    relative = f["rho"] / np.exp(-k * f["x"]) - 1.0
    c = np.sqrt(1.4)
    assert np.mean(np.abs(relative)) < 3e-4  # measured 1.0e-4 at 100-400 particles
    assert np.max(np.abs(relative)) < 2e-3  # largest at the walls (mirror particles): 3.3e-4
    assert np.max(np.abs(f["u"])) < 1e-3 * c  # measured 1.7e-4 c
    # without the body force the same stratified gas does not stay at rest
    falls = SPHSolver(column_config(n, g, SEED_EFFECTS))
    falls.advance(1.5)
    assert np.max(np.abs(falls.fields()["u"])) > 0.1 * c


def test_body_force_energy_with_the_potential_is_conserved():
    solver = SPHSolver(
        FluidConfig(
            regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
            n_particles=200,
            effects={**SEED_EFFECTS, "body_force": {"g": -0.5}},
        )
    )
    start = solver.diagnostics()
    solver.advance(1.5)  # the uniform gas falls, sloshes and heats
    end = solver.diagnostics()
    total = lambda d: d["total_energy"] + d["potential_energy"]  # noqa: E731
    potential_change = end["potential_energy"] - start["potential_energy"]
    assert potential_change < -1e-3 * total(start)  # the gas settled downwards
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) > 1e-3  # kinetic + internal alone is not conserved
    assert abs(total(end) / total(start) - 1.0) < 1e-5  # measured 1.1e-7 at 400 particles to t = 3
    assert start["potential_energy"] == pytest.approx(0.5 * 1.0 * 0.5)  # -g sum m x = 0.5 * M * x_mean


def test_body_force_limits_the_time_step_to_resolve_free_fall():
    cold = dict(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e-8),), n_particles=100)  # c ~ 1e-4 m/s
    # The wall repulsion (27) stops the falling gas at the wall: the mirror ghosts alone do not
    # (their pair forces vanish with the gap; measured: particle 0 reaches the wall at
    # t = 0.0316 s, its free fall from dx/2, and the run stops naming it).
    walls = {"mirror_particles": {}, "wall_repulsion": {}}
    slow = SPHSolver(FluidConfig(**cold, effects=walls))
    falling = SPHSolver(FluidConfig(**cold, effects={**walls, "body_force": {"g": -10.0}}))
    t = 0.1  # the gas falls 5 cm
    slow_steps, falling_steps = slow.advance(t), falling.advance(t)
    h = 1.3 * 0.01
    assert falling_steps >= t / (0.3 * np.sqrt(h / 10.0))  # dt <= force_step_factor sqrt(h / |g|)
    assert slow_steps < falling_steps


def test_gas_falling_onto_a_mirror_wall_stops_the_run_naming_the_particle():
    cold = dict(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e-8),), n_particles=100)
    falling = SPHSolver(FluidConfig(**cold, effects={"mirror_particles": {}, "body_force": {"g": -10.0}}))
    with pytest.raises(SimulationError, match=r"particle 0 .*pressed against the left wall"):
        falling.advance(0.1)
    assert falling.t == pytest.approx(np.sqrt(2 * 0.005 / 10.0), rel=0.01)  # free fall from dx/2
