"""Moving and fixed walls against exact shock solutions; wall pressure; wall work."""

import numpy as np
import pytest
from fluid_test_support import assert_physical

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock, reflected_shock
from fluid.verification import front_position, plateau_value

GAS = GasState(1.0, 0.0, 1.0)
PISTON_SPEED = 0.5


def piston_solver(n=400, t_end=0.4):
    config = FluidConfig(regions=(GasRegion(0.0, 1.0, GAS.rho, GAS.u, GAS.p),), n_particles=n, left_wall="moving")
    solver = SPHSolver(config)
    path = WallPath.linear(0.0, t_end, 0.0, PISTON_SPEED * t_end, PISTON_SPEED, PISTON_SPEED)
    solver.advance(t_end, left=path)
    return solver


def test_piston_drives_the_exact_shock():
    t_end = 0.4
    solver = piston_solver(t_end=t_end)
    assert_physical(solver)
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    f = solver.fields()
    x_piston = PISTON_SPEED * t_end
    shock = front_position(f["x"], f["rho"], 0.5 * (GAS.rho + exact.behind.rho), "right_to_left")
    assert shock == pytest.approx(exact.speed * t_end, abs=3 * (1.0 / 400))
    middle = (x_piston + 0.05, shock - 0.05)
    assert plateau_value(f["x"], f["rho"], *middle) == pytest.approx(exact.behind.rho, rel=0.01)
    assert plateau_value(f["x"], f["p"], *middle) == pytest.approx(exact.behind.p, rel=0.01)
    assert plateau_value(f["x"], f["u"], *middle) == pytest.approx(PISTON_SPEED, rel=0.01)
    # MLS wall pressure on the moving piston (wall heating makes the last particles hotter)
    assert solver.wall_pressure("left") == pytest.approx(exact.behind.p, rel=0.03)
    # the density fitted at the piston: the shocked gas's (wall heating lowers it by ~3 %)
    assert solver.wall_density("left") == pytest.approx(exact.behind.rho, rel=0.05)
    assert solver.wall_density("right") == pytest.approx(GAS.rho, rel=1e-3)


def test_moving_wall_work_closes_the_energy_balance():
    t_end = 0.4
    solver = piston_solver(t_end=t_end)
    d = solver.diagnostics()
    gained = d["total_energy"] - (GAS.p / 0.4 * 1.0)
    assert d["wall_work_left"] == pytest.approx(gained, rel=1e-4)
    # the exchanged work is what the exact solution says: p_behind * v_piston * t
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    assert d["wall_work_left"] == pytest.approx(exact.behind.p * PISTON_SPEED * t_end, rel=0.01)
    assert d["wall_pressure_work_left"] == pytest.approx(d["wall_work_left"], rel=0.02)
    assert d["wall_impulse_left"] == pytest.approx(exact.behind.p * t_end, rel=0.01)
    # the reported wall pressure's own impulse: the exact p_behind t too, and none on the fixed wall
    assert solver.wall_pressure_impulse("left") == pytest.approx(exact.behind.p * t_end, rel=0.01)
    assert d["wall_pressure_impulse_left"] == solver.wall_pressure_impulse("left")
    assert solver.wall_pressure_impulse("right") == 0.0


def test_wall_pressure_impulse_is_the_time_integral_of_the_wall_pressure():
    """Over an advance cut into many short ones, the impulse is the trapezoidal integral of the
    wall pressure read at their ends (the shock forming in front of the piston, a pressure that
    rises from p to p_behind)."""
    config = FluidConfig(regions=(GasRegion(0.0, 1.0, GAS.rho, GAS.u, GAS.p),), n_particles=400, left_wall="moving")
    solver = SPHSolver(config)
    t_end, pieces = 0.05, 200
    times = np.linspace(0.0, t_end, pieces + 1)
    pressures = [solver.wall_pressure("left")]
    for t0, t1 in zip(times[:-1], times[1:]):
        x0, x1 = PISTON_SPEED * t0, PISTON_SPEED * t1
        solver.advance(t1, left=WallPath.linear(t0, t1, x0, x1, PISTON_SPEED, PISTON_SPEED))
        pressures.append(solver.wall_pressure("left"))
    pressures = np.array(pressures)
    assert pressures[-1] > 1.5 * pressures[0], "the pressure rises over the run"
    trapezoid = float(np.sum(0.5 * (pressures[1:] + pressures[:-1]) * np.diff(times)))
    assert solver.wall_pressure_impulse("left") == pytest.approx(trapezoid, rel=5e-3)


def test_shock_reflects_from_a_fixed_wall_into_the_exact_state():
    pre = GasState(1.0, 0.0, 1.0)
    incident = piston_shock(pre, PISTON_SPEED, gamma=1.4, gas_side="right")
    post = incident.behind
    x_shock, length = 0.5, 1.0
    config = FluidConfig(
        regions=(GasRegion(0.0, x_shock, post.rho, post.u, post.p), GasRegion(x_shock, length, pre.rho, pre.u, pre.p)),
        n_particles=600,
        left_wall="moving",
    )
    solver = SPHSolver(config)
    t_hit = (length - x_shock) / incident.speed
    t_end = t_hit + 0.3
    path = WallPath.linear(0.0, t_end, 0.0, post.u * t_end, post.u, post.u)
    solver.advance(t_end, left=path)
    assert_physical(solver)
    reflected = reflected_shock(pre, post, gamma=1.4)
    f = solver.fields()
    x_reflected = length + reflected.speed * (t_end - t_hit)
    front = front_position(f["x"], f["rho"], 0.5 * (post.rho + reflected.behind.rho), "right_to_left")
    assert front == pytest.approx(x_reflected, abs=0.02)
    near_wall = (front + 0.04, length - 0.04)
    assert plateau_value(f["x"], f["p"], *near_wall) == pytest.approx(reflected.behind.p, rel=0.02)
    assert plateau_value(f["x"], f["rho"], *near_wall) == pytest.approx(reflected.behind.rho, rel=0.03)
    assert abs(plateau_value(f["x"], f["u"], *near_wall)) < 0.02 * PISTON_SPEED
    assert solver.wall_pressure("right") == pytest.approx(reflected.behind.p, rel=0.03)


def linear_pressure_solver(estimate, slope):
    """100 equally spaced particles on [0, 1] with p set to 2 + slope x."""
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
        n_particles=100,
        density="continuity",
        spacing="equal_spacing",
        wall_pressure=estimate,
    )
    solver = SPHSolver(config)
    ws = solver._ws
    ws.p[: ws.n_real] = 2.0 + slope * ws.x[: ws.n_real]
    return solver


def test_wall_pressure_fit_is_exact_for_a_linear_pressure():
    solver = linear_pressure_solver("mls", 3.0)
    assert solver.wall_pressure("left") == pytest.approx(2.0, rel=1e-12)
    assert solver.wall_pressure("right") == pytest.approx(5.0, rel=1e-12)


def test_limited_fit_stays_within_the_fitted_pressures():
    # p falls towards the left wall: the linear fit extrapolates below every particle's value;
    # the limited fit stops at the smallest, that of the particle next to the wall (x = 0.005)
    solver = linear_pressure_solver("mls_limited", 3.0)
    assert solver.wall_pressure("left") == pytest.approx(2.0 + 3.0 * 0.005, rel=1e-12)
    assert solver.wall_pressure("right") == pytest.approx(5.0 - 3.0 * 0.005, rel=1e-12)
    # a rarefaction's foot at the right wall: p = 1 on the last two particles, rising steeply
    # inland; every particle positive, yet the straight line through them ends below zero
    for name, expected in (("mls", None), ("mls_limited", 1.0)):
        solver = linear_pressure_solver(name, 0.0)
        ws = solver._ws
        x = ws.x[: ws.n_real]
        ws.p[: ws.n_real] = 1.0 + 1e4 * np.maximum(0.98 - x, 0.0)
        if expected is None:
            assert solver.wall_pressure("right") < 0.0
        else:
            assert solver.wall_pressure("right") == pytest.approx(expected, rel=1e-12)


def test_wall_force_estimate_is_the_push_the_gas_feels_and_does_the_wall_work():
    t_end = 0.4
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, GAS.rho, GAS.u, GAS.p),),
        n_particles=400,
        left_wall="moving",
        wall_pressure="wall_force",
    )
    solver = SPHSolver(config)
    # a gas at rest: the mirror ghosts push with p up to the lattice bias of the kernel sums
    assert solver.wall_pressure("left") == pytest.approx(GAS.p, rel=2e-3)
    assert solver.wall_pressure("right") == pytest.approx(GAS.p, rel=2e-3)
    path = WallPath.linear(0.0, t_end, 0.0, PISTON_SPEED * t_end, PISTON_SPEED, PISTON_SPEED)
    solver.advance(t_end, left=path)
    solver._particle_set()
    solver._rates()
    assert solver.wall_pressure("left") == solver._ws.wall_force[0]
    assert solver.wall_pressure("right") == -solver._ws.wall_force[1]
    # the pressure's work is the wall's work on the gas, not just within the 2 % of an estimate
    d = solver.diagnostics()
    assert d["wall_pressure_work_left"] == pytest.approx(d["wall_work_left"], rel=1e-9)


@pytest.mark.parametrize("kind", ["linear", "hermite"])
def test_wall_path_ends_and_velocity(kind):
    path = getattr(WallPath, kind)(1.0, 3.0, 0.1, 0.5, 0.3, -0.2)
    assert path.at(1.0) == pytest.approx((0.1, 0.3))
    assert path.at(3.0) == pytest.approx((0.5, -0.2))
    if kind == "hermite":  # v is dx/dt
        t, step = 2.2, 1e-6
        numeric = (path.at(t + step)[0] - path.at(t - step)[0]) / (2 * step)
        assert path.at(t)[1] == pytest.approx(numeric, rel=1e-7)


def test_moving_wall_needs_a_path_covering_the_interval():
    config = FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50, left_wall="moving")
    solver = SPHSolver(config)
    with pytest.raises(ValueError, match="left = None"):
        solver.advance(0.1)
    with pytest.raises(ValueError, match="covering"):
        solver.advance(0.1, left=WallPath.at_rest(0.0, 0.05, 0.0))
    with pytest.raises(ValueError, match="right = .*fixed"):
        solver.advance(0.1, left=WallPath.at_rest(0.0, 0.1, 0.0), right=WallPath.at_rest(0.0, 0.1, 1.0))


def test_ghost_pressure_is_the_normalised_pressure_push_of_the_mirror_pairs():
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, GAS.rho, GAS.u, GAS.p),),
        n_particles=400,
        left_wall="moving",
        wall_pressure="ghost_pressure",
    )
    solver = SPHSolver(config)
    # normalised by the push of a unit pressure on this lattice: a gas at rest gives the
    # pressure of its particles (the summation density makes it 0.99993 p at the wall)
    assert solver.wall_pressure("left") == pytest.approx(solver.fields()["p"][0], rel=1e-6)
    assert solver.wall_pressure("left") == pytest.approx(GAS.p, rel=1e-4)
    solver.advance(0.2, left=WallPath.linear(0.0, 0.2, 0.0, 0.1, PISTON_SPEED, PISTON_SPEED))
    ws, p = solver._ws, solver._ws.pairs
    n = p.count
    i, j, gw = p.i[:n], p.j[:n], p.gw[:n]
    ghost = j >= ws.n_real
    left = ghost & (ws.ghost_side[np.maximum(j - ws.n_real, 0)] == 0)
    weight = ws.m[i] * ws.m[j] * np.abs(gw)
    push = np.sum((weight * (ws.p_over_rho2[i] + ws.p_over_rho2[j]))[left])
    unit = solver._wall_pressure.unit_push[0]
    assert 0.99 < unit < 1.0  # the Gaussian's lattice bias at h/dx = 1.3
    assert solver.wall_pressure("left") == pytest.approx(push / unit, rel=1e-12)
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    assert solver.wall_pressure("left") == pytest.approx(exact.behind.p, rel=0.01)


def test_ghost_pressure_is_zero_across_a_vacuum_gap_and_never_negative():
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
        n_particles=100,
        left_wall="moving",
        wall_pressure="ghost_pressure",
    )
    solver = SPHSolver(config)
    # the wall withdraws at 10 c, twice the gas's escape speed 2 c/(gamma - 1): a gap opens
    path = WallPath.linear(0.0, 0.01, 0.0, -0.12, -12.0, -12.0)
    solver.advance(0.01, left=path)
    assert solver._ws.n_total > solver._ws.n_real  # ghosts exist, but beyond every support
    assert solver.wall_pressure("left") == 0.0
    mls = SPHSolver(FluidConfig(regions=config.regions, n_particles=100, left_wall="moving", wall_pressure="mls"))
    mls.advance(0.01, left=path)
    assert mls.wall_pressure("left") != 0.0  # the fit reads the gas, whatever the gap
