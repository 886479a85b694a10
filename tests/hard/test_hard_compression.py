"""Piston driven hard into the gas (scenarios/hard/hard_compression.yaml): 5x ambient pressure.

Impermeability and positivity at a compression of ~13; the deepest compression is bounded by the
adiabatic one (the shocks the piston sends only add entropy, which makes the gas stiffer).
"""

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
from scipy.optimize import brentq

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

AREA, P_GAS, P_AMB, LENGTH, GAMMA = 0.01, 1e5, 5e5, 1.0, 1.4


def adiabatic_deepest_compression():
    """q where the ambient work A p_amb q equals the gas's adiabatic energy gain (piston at rest)."""
    e0 = AREA * P_GAS * LENGTH / (GAMMA - 1.0)
    gain = lambda q: e0 * ((LENGTH / (LENGTH - q)) ** (GAMMA - 1.0) - 1.0)  # noqa: E731
    return brentq(lambda q: AREA * P_AMB * q - gain(q), 0.5, LENGTH * (1 - 1e-9))


@pytest.fixture(scope="module")
def compression(tmp_path_factory):
    return run_case("hard_compression", tmp_path_factory.mktemp("compression"))


def test_hard_compression_is_sound(compression):
    summary, res, scenario = compression
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_impermeable(res, scenario)
    assert_ordered(res)
    q_deepest = adiabatic_deepest_compression()
    assert q_deepest == pytest.approx(0.927, abs=1e-3)
    assert_bounded(res, 0.0, q_deepest * 1.002)  # SPH's own error may not cross the bound by more
    assert_energy_balance(summary, "implicit")


def test_hard_compression_reaches_a_large_compression(compression):
    _, res, _ = compression
    q = res["interface/displacement"]
    assert LENGTH / (LENGTH - q.max()) > 10  # the gas column squeezed to less than a tenth
    assert res["diagnostics/fluid/min_density"].min() > 0 and res["interface/pressure"].max() > 20 * P_GAS
