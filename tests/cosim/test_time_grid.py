"""cosim.time_grid: ticks t_start + n H ending exactly on end_time, steps that land on every tick."""

import math

import pytest

from cosim.errors import CosimError
from cosim.time_grid import TimeGrid, exact_step, reachable_steps


@pytest.mark.parametrize(
    "start, step, end",
    [
        (0.0, 1e-5, 0.03),
        (1e-3, 3e-5, 1e-3 + 0.0123),
        (-0.5, 0.1, 0.5),
        (0.25, 1 / 3, 0.25 + 10 / 3),
        (7e-6, 1e-5, 7e-6 + 0.01),
    ],
)
def test_every_tick_is_reached_exactly_and_the_last_is_end_time(start, step, end):
    grid = TimeGrid(start, step, end)
    assert grid.n_steps == round((end - start) / step)
    assert grid.time(0) == start and grid.time(grid.n_steps) == end
    for n in range(grid.n_steps):
        assert grid.time(n) + grid.step(n) == grid.time(n + 1)
        assert grid.step(n) == pytest.approx(step, rel=1e-9)
        assert grid.time(n) == pytest.approx(start + n * step, rel=1e-12, abs=1e-15)
    for count in (2, 3, 7):
        for n in (0, grid.n_steps - 1):
            subs = grid.sub_steps(n, count)
            assert len(subs) == count and subs[0][0] == grid.time(n)
            assert all(t + h == t_next for (t, h), (t_next, _) in zip(subs, subs[1:]))
            assert subs[-1][0] + subs[-1][1] == grid.time(n + 1)


def test_exact_step_finds_the_float_that_lands_on_the_target():
    assert exact_step(0.0, 0.3) == 0.3
    t0, t1 = 1e-3, 1e-3 + 1e-5
    assert t0 + exact_step(t0, t1) == t1
    assert 2999 * 1e-5 + 1e-5 != 0.03 and 2999 * 1e-5 + exact_step(2999 * 1e-5, 0.03) == 0.03


def test_an_end_time_no_step_reaches_is_refused():
    """From t = -1 no float step lands on 1e-20 (the sums near 0 are spaced by ulp(1))."""
    assert exact_step(-1.0, 1e-20) is None
    with pytest.raises(
        CosimError, match=r"no floating-point step size takes an FMU from t = -1.0 exactly to t = 1e-20"
    ):
        reachable_steps([-1.0, 1e-20])
    # an interior point that cannot be reached moves by less than an ulp of the step
    (t0, h0), (t1, h1) = reachable_steps([-1.0, 1e-20, 1.0])
    assert t1 == t0 + h0 and abs(t1 - 1e-20) <= math.ulp(1.0) and t1 + h1 == 1.0
