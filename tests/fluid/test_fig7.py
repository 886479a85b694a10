"""The seed paper's Fig. 7: the fluid state at t = 0.743 ms, before the shock reaches the wall."""

import numpy as np
import pytest
from fluid_test_support import assert_physical, fig7_config

from fluid import SPHSolver
from fluid.riemann import solve_riemann
from fluid.verification import front_position, l1_error, plateau_value

T_FIG7 = 0.743e-3
EXACT = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), gamma=1.4)


@pytest.fixture(scope="module")
def fig7():
    solver = SPHSolver(fig7_config(500))
    solver.advance(T_FIG7)
    return solver


def test_exact_solution_still_holds_in_the_tube():
    assert EXACT.arrival_time(0.0, x0=0.5) > T_FIG7
    assert EXACT.arrival_time(1.0, x0=0.5) > T_FIG7


def test_fig7_l1_errors(fig7):
    assert_physical(fig7)
    f = fig7.fields()
    exact = EXACT.sample(f["x"], T_FIG7, x0=0.5)
    # measured 1.65e-2 kg/m3, 1.23 m/s, 1.81e3 Pa (README, "Fig. 7"); bounds ~20 % above
    assert l1_error(f["rho"], exact.rho) < 0.020
    assert l1_error(f["u"], exact.u) < 1.5
    assert l1_error(f["p"], exact.p) < 2.2e3


def test_fig7_star_pressure_and_shock_position(fig7):
    f = fig7.fields()
    waves = EXACT.wave_positions(T_FIG7, x0=0.5)
    shock = front_position(f["x"], f["rho"], 0.5 * (1.0 + EXACT.rho_star_left), "left_to_right")
    spacing_ahead = 0.5 / np.sum(f["x"] < waves["left_head"])
    assert abs(shock - waves["left_head"]) < 2.0 * spacing_ahead
    p_star = plateau_value(f["x"], f["p"], shock + 0.02, waves["right_tail"] - 0.02)
    assert p_star == pytest.approx(EXACT.p_star, rel=0.03)


# The exact shock is 5.3 cm from the left wall, so the wall still sees p = 1e5.  At 500 particles
# (45 in the gas at the wall, h = 1.4 cm) the smeared shock's foot is already within a kernel
# support of the wall: the first particles have p = 1.006e5, 1.018e5, 1.067e5.  The paper's linear
# extrapolation (mls) undershoots that rise back to 0.996e5; the ghosts' push (ghost_pressure,
# wall_force), which integrates the particles within ~2 h, feels it: +1.2 % at 500 particles,
# -0.12 % (its lattice bias) from 1000 on; the limited fit +0.63 % at 500, -0.01 % from 1000 on
# (measured, docs/measurements/fluid.md).  Each estimate is held to 5e-3 at the resolution where the gas it
# reads is undisturbed.
@pytest.mark.slow
@pytest.mark.parametrize(
    "estimate, n", [("mls", 500), ("mls_limited", 1000), ("ghost_pressure", 1000), ("wall_force", 1000)]
)
def test_fig7_wall_pressure_is_still_the_initial_one(estimate, n):
    solver = SPHSolver(fig7_config(n, wall_pressure=estimate))
    solver.advance(T_FIG7)
    assert solver.wall_pressure("left") == pytest.approx(1e5, rel=5e-3)
    assert solver.wall_pressure("right") == pytest.approx(1e6, rel=5e-3)
