"""Tests of the exact Riemann solver ``fluid.riemann`` against Toro's published values and against
conservation laws written out independently here (Rankine-Hugoniot, isentropic fans)."""

import math

import numpy as np
import pytest

from fluid.riemann import GasState, piston_shock, reflected_shock, solve_riemann

GAMMA = 1.4

# Toro (2009), Table 4.1 (data) and Table 4.2 (exact p*, u*, rho*_L, rho*_R), digits as printed.
TORO_TESTS = {
    1: ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), ("0.30313", "0.92745", "0.42632", "0.26557")),
    2: ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), ("0.00189", "0.00000", "0.02185", "0.02185")),
    3: ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), ("460.894", "19.5975", "0.57506", "5.99924")),
    4: ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), ("46.0950", "-6.19633", "5.99242", "0.57511")),
}
TORO_TEST5_PRINTED = ("1691.64", "8.68975", "14.2823", "31.0426")
# Toro's descriptions of the waves of tests 1-5 (left wave, right wave).
TORO_WAVE_KINDS = {
    1: ("rarefaction", "shock"),
    2: ("rarefaction", "rarefaction"),
    3: ("rarefaction", "shock"),
    4: ("shock", "rarefaction"),
    5: ("shock", "shock"),
}
# The seed case: gas next to the piston (left) against the high-pressure gas (right).
SEED_LEFT, SEED_RIGHT = (1.0, 0.0, 1e5), (10.0, 0.0, 1e6)


def assert_matches_printed(value, printed):
    """|value - printed| within half a unit of the last printed digit."""
    half_unit = 0.5 * 10.0 ** -len(printed.split(".")[1])
    assert abs(value - float(printed)) <= half_unit * (1 + 1e-9), (value, printed)


def toro_test5():
    """Test 5 is the collision of the right shock of test 3 with the left shock of test 4.

    Table 4.1 prints those states rounded to six digits; Table 4.2's test-5 row is the solution
    for the unrounded states (the rounded ones give p* = 1691.647, u* = 8.68977).
    """
    test3, test4 = solve_riemann(*TORO_TESTS[3][:2]), solve_riemann(*TORO_TESTS[4][:2])
    left = GasState(test3.rho_star_right, test3.u_star, test3.p_star)
    right = GasState(test4.rho_star_left, test4.u_star, test4.p_star)
    for state, printed in ((left, (5.99924, 19.5975, 460.894)), (right, (5.99242, -6.19633, 46.0950))):
        assert np.allclose((state.rho, state.u, state.p), printed, rtol=1e-5)
    return left, right


def all_problems():
    problems = {f"toro{n}": data[:2] for n, data in TORO_TESTS.items()}
    problems["toro5"] = toro_test5()
    problems["seed"] = (SEED_LEFT, SEED_RIGHT)
    return problems


PROBLEMS = all_problems()


def conserved(rho, u, p):
    return np.array([rho, rho * u, p / (GAMMA - 1.0) + 0.5 * rho * u * u])


def flux(rho, u, p):
    energy = p / (GAMMA - 1.0) + 0.5 * rho * u * u
    return np.array([rho * u, rho * u * u + p, u * (energy + p)])


def star_states(solution):
    return (
        (solution.rho_star_left, solution.u_star, solution.p_star),
        (solution.rho_star_right, solution.u_star, solution.p_star),
    )


@pytest.mark.parametrize("number", sorted(TORO_TESTS))
def test_star_region_matches_toro_table_4_2(number):
    left, right, printed = TORO_TESTS[number]
    solution = solve_riemann(left, right, GAMMA)
    computed = (solution.p_star, solution.u_star, solution.rho_star_left, solution.rho_star_right)
    for value, digits in zip(computed, printed):
        assert_matches_printed(value, digits)


def test_toro_test5_star_region_from_the_colliding_shocks():
    solution = solve_riemann(*toro_test5(), GAMMA)
    computed = (solution.p_star, solution.u_star, solution.rho_star_left, solution.rho_star_right)
    for value, digits in zip(computed, TORO_TEST5_PRINTED):
        assert_matches_printed(value, digits)


@pytest.mark.parametrize("number", sorted(TORO_WAVE_KINDS))
def test_wave_kinds_are_toros(number):
    solution = solve_riemann(*PROBLEMS[f"toro{number}"], GAMMA)
    assert (solution.left_wave.kind, solution.right_wave.kind) == TORO_WAVE_KINDS[number]
    speeds = list(solution.wave_speeds().values())
    assert speeds == sorted(speeds)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_rankine_hugoniot_holds_across_every_shock(name):
    solution = solve_riemann(*PROBLEMS[name], GAMMA)
    shocks = 0
    for outer, star, wave in zip(
        (solution.left, solution.right), star_states(solution), (solution.left_wave, solution.right_wave)
    ):
        if wave.kind != "shock":
            continue
        shocks += 1
        outer = (outer.rho, outer.u, outer.p)
        flux_jump = flux(*star) - flux(*outer)
        state_jump = wave.head_speed * (conserved(*star) - conserved(*outer))
        scale = np.maximum(np.abs(flux(*star)), np.abs(flux(*outer))) + np.abs(state_jump)
        assert np.all(np.abs(flux_jump - state_jump) <= 1e-12 * scale), (flux_jump, state_jump)
    assert shocks == sum(kind == "shock" for kind in (solution.left_wave.kind, solution.right_wave.kind))


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_rarefaction_fans_are_isentropic_simple_waves(name):
    solution = solve_riemann(*PROBLEMS[name], GAMMA)
    t = 1.0
    for side, outer, wave in (
        ("left", solution.left, solution.left_wave),
        ("right", solution.right, solution.right_wave),
    ):
        if wave.kind != "rarefaction":
            continue
        s = np.linspace(wave.head_speed, wave.tail_speed, 201)[1:-1]
        rho, u, p, e = solution.sample(s * t, t)
        np.testing.assert_allclose(p / rho**GAMMA, outer.p / outer.rho**GAMMA, rtol=1e-12)
        a = np.sqrt(GAMMA * p / rho)
        sign = 1.0 if side == "left" else -1.0  # the invariant carried through the fan
        invariant = outer.u + sign * 2.0 * outer.sound_speed(GAMMA) / (GAMMA - 1.0)
        np.testing.assert_allclose(
            u + sign * 2.0 * a / (GAMMA - 1.0), invariant, atol=1e-12 * (abs(invariant) + a.max())
        )
        np.testing.assert_allclose(u - sign * a, s, atol=1e-12 * (np.abs(s).max() + a.max()))
        np.testing.assert_allclose(e, p / ((GAMMA - 1.0) * rho), rtol=1e-14)
        star = solution.rho_star_left if side == "left" else solution.rho_star_right
        edges = solution.sample(np.array([wave.head_speed, wave.tail_speed]) * t, t)
        np.testing.assert_allclose(edges.rho, [outer.rho, star], rtol=1e-12)
        np.testing.assert_allclose(edges.p, [outer.p, solution.p_star], rtol=1e-12)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_contact_carries_pressure_and_velocity_continuously(name):
    solution = solve_riemann(*PROBLEMS[name], GAMMA)
    t, eps = 0.1, 1e-9
    rho, u, p, _ = solution.sample(solution.u_star * t + np.array([-eps, eps]), t)
    np.testing.assert_allclose(rho, [solution.rho_star_left, solution.rho_star_right], rtol=1e-14)
    assert u[0] == u[1] == solution.u_star and p[0] == p[1] == solution.p_star


def test_star_state_is_consistent_from_both_sides_for_random_problems():
    """Hundreds of problems (pressure ratios up to 1e8): u* from each wave's own jump law agrees."""
    rng = np.random.default_rng(20240601)
    for _ in range(300):
        rho = 10.0 ** rng.uniform(-2, 2, 2)
        p = 10.0 ** rng.uniform(-4, 4, 2)
        a = np.sqrt(GAMMA * p / rho)
        critical = 2.0 * a.sum() / (GAMMA - 1.0)
        u_left = rng.uniform(-2, 2) * a.max()
        u_right = u_left + rng.uniform(-3.0 * critical, 0.99 * critical)
        left, right = GasState(rho[0], u_left, p[0]), GasState(rho[1], u_right, p[1])
        solution = solve_riemann(left, right, GAMMA)
        assert not solution.vacuum and solution.p_star > 0 and solution.iterations <= 12
        velocities = []
        for sign, outer, rho_star in ((-1.0, left, solution.rho_star_left), (1.0, right, solution.rho_star_right)):
            if solution.p_star > outer.p:  # shock: mass flux from the Hugoniot, m^2 = [p] / [1/rho]
                mass_flux = math.sqrt((solution.p_star - outer.p) / (1.0 / outer.rho - 1.0 / rho_star))
                velocities.append(outer.u + sign * (solution.p_star - outer.p) / mass_flux)
            else:  # rarefaction: isentropic, with the Riemann invariant through the fan
                assert rho_star == pytest.approx(outer.rho * (solution.p_star / outer.p) ** (1 / GAMMA), rel=1e-13)
                a_star = math.sqrt(GAMMA * solution.p_star / rho_star)
                velocities.append(outer.u - sign * 2.0 * (outer.sound_speed(GAMMA) - a_star) / (GAMMA - 1.0))
        scale = a.sum() + abs(u_left) + abs(u_right)
        assert abs(velocities[0] - solution.u_star) <= 1e-10 * scale
        assert abs(velocities[1] - solution.u_star) <= 1e-10 * scale


@pytest.mark.parametrize("name", ["toro1", "toro3", "seed"])
def test_sampled_solution_conserves_mass_momentum_and_energy(name):
    """Midpoint rule over the tube at time t: the change equals t (F(W_L) - F(W_R)).

    Each cell cut by a discontinuity errs by at most |jump| dx, so the bound is 3 jumps' worth.
    """
    solution = solve_riemann(*PROBLEMS[name], GAMMA)
    half_width = 1.0
    t = 0.9 * half_width / max(abs(solution.left_wave.head_speed), abs(solution.right_wave.head_speed))
    cells = 200_000
    dx = 2.0 * half_width / cells
    x = -half_width + dx * (np.arange(cells) + 0.5)
    fields = solution.sample(x, t)
    total = conserved(fields.rho, fields.u, fields.p).sum(axis=1) * dx
    left, right = solution.left, solution.right
    initial = half_width * (conserved(left.rho, left.u, left.p) + conserved(right.rho, right.u, right.p))
    expected = initial + t * (flux(left.rho, left.u, left.p) - flux(right.rho, right.u, right.p))
    values = conserved(fields.rho, fields.u, fields.p)
    bound = 3.0 * (values.max(axis=1) - values.min(axis=1)) * dx
    assert np.all(np.abs(total - expected) <= bound), (total - expected, bound)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_mirrored_problem_gives_the_mirrored_solution(name):
    left, right = (GasState(*s) if not isinstance(s, GasState) else s for s in PROBLEMS[name])
    solution = solve_riemann(left, right, GAMMA)
    mirror = solve_riemann(right.mirrored(), left.mirrored(), GAMMA)
    assert mirror.p_star == pytest.approx(solution.p_star, rel=1e-13)
    assert mirror.u_star == pytest.approx(-solution.u_star, abs=1e-13 * abs(solution.u_star) + 1e-300)
    assert mirror.rho_star_left == pytest.approx(solution.rho_star_right, rel=1e-13)
    assert (mirror.left_wave.kind, mirror.right_wave.kind) == (solution.right_wave.kind, solution.left_wave.kind)
    x = np.random.default_rng(1).uniform(-1.0, 1.0, 5000)
    t = 0.5 / max(abs(solution.left_wave.head_speed), abs(solution.right_wave.head_speed))
    direct, mirrored = solution.sample(x, t), mirror.sample(-x, t)
    np.testing.assert_allclose(mirrored.rho, direct.rho, rtol=1e-12)
    np.testing.assert_allclose(mirrored.p, direct.p, rtol=1e-12)
    np.testing.assert_allclose(-mirrored.u, direct.u, rtol=1e-12, atol=1e-12 * np.abs(direct.u).max())


def test_seed_case_numbers_of_the_guide():
    solution = solve_riemann(SEED_LEFT, SEED_RIGHT, GAMMA)
    assert abs(solution.p_star - 2.848e5) < 50.0
    assert abs(solution.u_star - (-307.0)) < 0.5  # towards the low-pressure gas, i.e. the piston
    assert solution.left_wave.kind == "shock" and abs(solution.left_wave.head_speed - (-601.0)) < 0.5
    membrane, piston, wall = 0.5, 0.0, 1.0
    arrival = solution.arrival_time(piston, x0=membrane)
    assert abs(arrival - 0.83e-3) < 0.005e-3
    assert solution.arrival_time(wall, x0=membrane) > arrival  # the rarefaction reaches its wall later
    shock_position = solution.wave_positions(0.743e-3, x0=membrane)["left_head"]
    assert abs(shock_position - piston - 0.05) < 0.005  # "about 5 cm from the piston" at 0.743 ms


def test_arrival_time_is_when_the_boundary_state_first_changes():
    solution = solve_riemann(*PROBLEMS["seed"], GAMMA)
    for boundary in (0.0, 1.0):
        arrival = solution.arrival_time(boundary, x0=0.5)
        before = solution.sample(np.array([boundary]), arrival * (1 - 1e-9), x0=0.5)
        after = solution.sample(np.array([boundary]), arrival * (1 + 1e-6), x0=0.5)
        initial = solution.sample(np.array([boundary]), 0.0, x0=0.5)
        assert before.p[0] == initial.p[0] and after.p[0] != initial.p[0]
    assert solution.arrival_time(0.5, x0=0.5) == 0.0
    rightward = solve_riemann(*PROBLEMS["toro5"], GAMMA)  # every wave of test 5 moves right
    assert rightward.left_wave.head_speed > 0 and rightward.arrival_time(-1.0) == math.inf


def test_vacuum_generation_gives_the_vacuum_solution():
    left, right = GasState(1.0, -4.0, 0.4), GasState(1.0, 4.0, 0.4)
    solution = solve_riemann(left, right, GAMMA)
    a = left.sound_speed(GAMMA)
    assert solution.vacuum and solution.p_star == 0.0 and math.isnan(solution.u_star)
    assert solution.left_wave.tail_speed == pytest.approx(-4.0 + 2.0 * a / (GAMMA - 1.0), rel=1e-14)
    assert solution.right_wave.tail_speed == pytest.approx(4.0 - 2.0 * a / (GAMMA - 1.0), rel=1e-14)
    t = 0.1
    inside = solution.sample(np.linspace(0.9, -0.9, 7) * solution.right_wave.tail_speed * t, t)
    assert np.all(inside.rho == 0.0) and np.all(inside.p == 0.0) and np.all(np.isnan(inside.u))
    fan = solution.sample(np.linspace(solution.left_wave.head_speed, solution.left_wave.tail_speed, 50)[1:-1] * t, t)
    np.testing.assert_allclose(fan.p / fan.rho**GAMMA, left.p / left.rho**GAMMA, rtol=1e-10)
    # just below the positivity limit (4.40) the star pressure is small and positive
    critical = 2.0 * 2.0 * a / (GAMMA - 1.0)
    pressures = [
        solve_riemann((1.0, -0.5 * du, 0.4), (1.0, 0.5 * du, 0.4), GAMMA).p_star
        for du in critical * np.array([0.9, 0.99, 0.999])
    ]
    assert pressures[0] > pressures[1] > pressures[2] > 0.0 and pressures[2] < 1e-6 * 0.4


def test_sample_keeps_the_shape_and_returns_initial_data_at_t0():
    solution = solve_riemann(*PROBLEMS["toro1"], GAMMA)
    x = np.linspace(0.0, 1.0, 12).reshape(3, 4)
    fields = solution.sample(x, 0.2, x0=0.5)
    assert all(field.shape == (3, 4) for field in fields)
    rho, u, p, e = solution.sample(np.array([0.2, 0.7]), 0.0, x0=0.5)
    assert list(rho) == [1.0, 0.125] and list(u) == [0.0, 0.0] and list(p) == [1.0, 0.1]
    np.testing.assert_allclose(e, [1.0 / 0.4, 0.1 / (0.4 * 0.125)], rtol=1e-15)


def incident_shock(pressure_ratio, wall_side):
    """Gas at rest ahead of a shock running towards the wall, and the gas behind it (Hugoniot)."""
    ahead = GasState(1.2, 0.0, 1e5)
    p_behind = pressure_ratio * ahead.p
    rho_behind = ahead.rho * ((GAMMA + 1) * pressure_ratio + GAMMA - 1) / ((GAMMA - 1) * pressure_ratio + GAMMA + 1)
    mass_flux = math.sqrt((p_behind - ahead.p) / (1 / ahead.rho - 1 / rho_behind))
    direction = 1.0 if wall_side == "right" else -1.0
    return ahead, GasState(rho_behind, direction * (p_behind - ahead.p) / mass_flux, p_behind)


@pytest.mark.parametrize("wall_side", ["left", "right"])
@pytest.mark.parametrize("pressure_ratio", [1.001, 2.0, 10.0, 1e3, 1e6])
def test_reflected_shock_brings_the_gas_to_rest_at_the_wall(pressure_ratio, wall_side):
    pre, post = incident_shock(pressure_ratio, wall_side)
    reflected = reflected_shock(pre, post, GAMMA)
    wall = reflected.behind
    assert reflected.ahead == post and wall.u == 0.0
    assert (reflected.speed < 0) == (wall_side == "right")  # it runs back, away from the wall
    # Rankine-Hugoniot in the wall frame: mass, momentum, energy fluxes through the reflected shock
    w_ahead, w_behind = post.u - reflected.speed, -reflected.speed
    fluxes = [
        (s.rho * w, s.rho * w * w + s.p, GAMMA * s.p / ((GAMMA - 1) * s.rho) + 0.5 * w * w)
        for s, w in ((post, w_ahead), (wall, w_behind))
    ]
    np.testing.assert_allclose(fluxes[1], fluxes[0], rtol=1e-12)
    # the shock-tube textbook relation for the reflected pressure ratio
    pi = post.p / pre.p
    expected = ((3 * GAMMA - 1) * pi - (GAMMA - 1)) / ((GAMMA - 1) * pi + GAMMA + 1)
    assert wall.p / post.p == pytest.approx(expected, rel=1e-12)
    # the wall as a symmetry plane: two equal streams colliding (Newton on Toro's f instead)
    mirror_pair = (post, post.mirrored()) if wall_side == "right" else (post.mirrored(), post)
    collision = solve_riemann(*mirror_pair, GAMMA)
    assert collision.p_star == pytest.approx(wall.p, rel=1e-12)
    assert collision.rho_star_left == pytest.approx(wall.rho, rel=1e-12)
    outgoing = collision.left_wave if wall_side == "right" else collision.right_wave
    assert outgoing.head_speed == pytest.approx(reflected.speed, rel=1e-12)


def test_reflected_shock_of_the_seed_case():
    solution = solve_riemann(SEED_LEFT, SEED_RIGHT, GAMMA)
    post = GasState(solution.rho_star_left, solution.u_star, solution.p_star)
    reflected = reflected_shock(solution.left, post, GAMMA)
    assert reflected.behind.u == 0.0 and reflected.speed > 0  # wall (piston) on the left
    assert reflected.behind.p > 2.0 * solution.p_star


@pytest.mark.parametrize("gas_side", ["left", "right"])
@pytest.mark.parametrize("mach", [1e-4, 0.1, 1.0, 10.0])
def test_piston_shock(gas_side, mach):
    gas = GasState(1.0, 0.0, 1e5)
    a = gas.sound_speed(GAMMA)
    velocity = mach * a * (1.0 if gas_side == "right" else -1.0)
    shock = piston_shock(gas, velocity, GAMMA, gas_side=gas_side)
    assert shock.behind.u == velocity and (shock.speed > velocity) == (gas_side == "right")
    jump = flux(shock.behind.rho, velocity, shock.behind.p) - flux(gas.rho, gas.u, gas.p)
    state_jump = shock.speed * (
        conserved(shock.behind.rho, velocity, shock.behind.p) - conserved(gas.rho, gas.u, gas.p)
    )
    np.testing.assert_allclose(jump, state_jump, rtol=1e-10, atol=1e-13 * np.abs(state_jump).max())
    # the textbook piston relation V / a = 2 / (gamma + 1) (M_s - 1 / M_s), M_s the shock Mach number
    shock_mach = abs(shock.speed) / a
    assert mach == pytest.approx(2.0 / (GAMMA + 1.0) * (shock_mach - 1.0 / shock_mach), rel=1e-9)
    if mach <= 0.1:  # a weak piston is linear acoustics: dp = rho a |V| to first order in M
        assert abs((shock.behind.p - gas.p) / (gas.rho * a * abs(velocity)) - 1.0) < mach
    # the piston face as a symmetry plane: the gas against its mirror image moving at 2V - u
    mirror = GasState(gas.rho, 2.0 * velocity - gas.u, gas.p)
    pair = (mirror, gas) if gas_side == "right" else (gas, mirror)
    assert solve_riemann(*pair, GAMMA).p_star == pytest.approx(shock.behind.p, rel=1e-12)


@pytest.mark.parametrize(
    "field, value",
    [
        ("rho", 0.0),
        ("rho", -1.0),
        ("rho", math.nan),
        ("rho", math.inf),
        ("p", 0.0),
        ("p", -2.5),
        ("p", math.nan),
        ("u", math.nan),
        ("u", math.inf),
    ],
)
def test_bad_state_is_rejected_naming_parameter_and_value(field, value):
    state = {"rho": 1.0, "u": 0.0, "p": 1.0, field: value}
    with pytest.raises(ValueError, match=rf"{field} = {value!r} is not allowed: .*finite"):
        GasState(**state)
    with pytest.raises(ValueError, match=rf"right\.{field} = {value!r}"):
        solve_riemann((1.0, 0.0, 1.0), (state["rho"], state["u"], state["p"]))


@pytest.mark.parametrize("gamma", [1.0, 0.5, -1.4, math.nan, math.inf, "1.4"])
def test_bad_gamma_is_rejected(gamma):
    with pytest.raises(ValueError, match=r"gamma = .* is not allowed: .*> 1"):
        solve_riemann((1.0, 0.0, 1.0), (1.0, 0.0, 1.0), gamma)


def test_other_bad_inputs_are_rejected():
    solution = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
    with pytest.raises(ValueError, match=r"t = -0.1 is not allowed: .*>= 0"):
        solution.sample(np.zeros(3), -0.1)
    with pytest.raises(ValueError, match=r"left = \(1.0, 0.0\) is not allowed: give a GasState or \(rho, u, p\)"):
        solve_riemann((1.0, 0.0), (1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match=r"gas_side = 'up' is not allowed"):
        piston_shock((1.0, 0.0, 1.0), 1.0, gas_side="up")
    with pytest.raises(ValueError, match=r"piston_velocity = -1.0 is not allowed: .*rarefaction"):
        piston_shock((1.0, 0.0, 1.0), -1.0, gas_side="right")
    pre, post = incident_shock(3.0, "right")
    with pytest.raises(ValueError, match=r"pre_shock.u = 5.0 is not allowed: .*at rest"):
        reflected_shock(GasState(pre.rho, 5.0, pre.p), post)
    with pytest.raises(ValueError, match=r"post_shock.p = .* is not allowed: .*compresses"):
        reflected_shock(pre, GasState(2.0 * pre.rho, 10.0, 0.5 * pre.p))
    with pytest.raises(ValueError, match=r"post_shock = .* not joined to pre_shock by a shock"):
        reflected_shock(pre, GasState(post.rho, 1.1 * post.u, post.p))
