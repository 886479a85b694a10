"""Long run (scenarios/hard/long_run.yaml): ten piston periods, explicit staggering.

Bounded energy drift: the energy balance stays within its tolerance at every recorded step of
the run (the summary's relative error is the largest over the run), and the piston's amplitude
only decays (radiation into the gas).
"""

import numpy as np
import pytest
from hard_support import (
    assert_bounded,
    assert_energy_balance,
    assert_finished_and_finite,
    assert_impermeable,
    assert_ordered,
    assert_positive,
    run_case,
)

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

V0, OMEGA = 10.0, (2.0e6 / 0.5) ** 0.5  # m/s, rad/s: amplitude v0 / omega = 5 mm


def test_long_run_keeps_its_energy_over_ten_periods(tmp_path):
    summary, res, scenario = run_case("long_run", tmp_path)
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_impermeable(res, scenario)
    assert_ordered(res)
    assert_bounded(res, -V0 / OMEGA * 1.001, V0 / OMEGA * 1.001)
    assert_energy_balance(summary, "serial_staggered")
    t, error = res["energy/balance/time"], res["energy/balance/balance_error"]
    periods = t[-1] * OMEGA / (2 * np.pi)
    assert periods > 9.9
    scale = summary.extras["energy_balance"]["scale_J"]
    # drift per period: a straight-line fit of the error over the run, per period, well inside the bound
    slope = np.polyfit(t, error, 1)[0] * 2 * np.pi / OMEGA
    assert abs(slope) * periods < 0.02 * scale
