"""The hard cases' 2D rows (docs/measurements/hard.md, "The 2D rows"): the light piston with the
planar fluid (fluid.dimension 2, a periodic channel of 12 rows) below and above the explicit limit
of serial staggering with the second-order predictor (1.83 in the plane, 1.86 in 1D)."""

import math

import pytest
from hard_support import assert_energy_balance, assert_finished_and_finite, assert_positive, run_case

from cosim.errors import CosimError

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

ADDED_MASS = 1.0 * math.sqrt(1.4 * 1e5 / 1.0) * 0.01 * 1e-5  # rho c A H [kg]
PLANE = ("fluid.dimension=2", "fluid.channel_rows=12")
EXPLICIT = ("coupling.strategy=serial_staggered", "coupling.predictor=second_order")


def test_explicit_staggering_in_the_plane_is_sound_below_its_limit(tmp_path):
    summary, res, _ = run_case(
        "light_piston", tmp_path, *EXPLICIT, *PLANE, f"structure.parameters.mass={ADDED_MASS / 0.5}"
    )
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_energy_balance(summary, "serial_staggered")  # measured 1.0e-3 of the gross wall work


def test_explicit_staggering_in_the_plane_does_not_finish_above_its_limit(tmp_path):
    with pytest.raises(CosimError) as info:  # the planar fluid's error or the guard, not NaNs
        run_case("light_piston", tmp_path, *EXPLICIT, *PLANE, f"structure.parameters.mass={ADDED_MASS / 2.0}")
    text = str(info.value)
    assert "periodic period" in text or "time step collapse" in text or "instability" in text
