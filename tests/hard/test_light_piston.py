"""Light piston (scenarios/hard/light_piston.yaml): added-mass ratio rho c A H / m = 10.

Explicit staggering is unstable there (the stability study, docs/measurements/hard.md, finds the limits
per predictor); the guard must stop it with the added-mass message, never with NaNs. Implicit
coupling stays stable and follows the massless-piston solution. A heavy piston (ratio 1e-3) is
fine with explicit staggering.
"""

import math

import h5py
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

from cosim.errors import DivergenceError

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

RHO_C_A = 1.0 * math.sqrt(1.4 * 1e5 / 1.0) * 0.01  # kg/s: the gas's acoustic load per m/s of the piston
ADDED_MASS = RHO_C_A * 1e-5  # rho c A H [kg]
NET_FORCE, K = 0.01 * (1.05e5 - 1e5), 1.0e3  # N: ambient minus gas pressure on A; N/m


def massless_piston(t):
    """A(p_amb - p) - k q = rho c A q': q = q_s (1 - exp(-t k / (rho c A))) (acoustic, before echoes)."""
    return NET_FORCE / K * (1.0 - np.exp(-np.asarray(t) * K / RHO_C_A))


@pytest.fixture(scope="module")
def implicit(tmp_path_factory):
    return run_case("light_piston", tmp_path_factory.mktemp("light_implicit"))


def test_implicit_coupling_is_sound_at_ratio_10(implicit):
    summary, res, scenario = implicit
    assert scenario.structure.mass == pytest.approx(ADDED_MASS / 10, rel=1e-3)
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_impermeable(res, scenario)
    assert_ordered(res)
    assert_bounded(res, 0.0, NET_FORCE / K)  # pushed in, never past the static deflection
    assert_energy_balance(summary, "implicit")
    report = summary.extras["strategy"]
    assert report["flagged_steps"] == 0 and report["iterations_max"] <= 10


@pytest.fixture(scope="module")
def implicit_400(tmp_path_factory):
    return run_case(
        "light_piston",
        tmp_path_factory.mktemp("light_implicit_400"),
        "fluid.n_particles=400",
        "output.snapshot_times=[]",
    )


def massless_error(res):
    t, q = res["interface/time"], res["interface/displacement"]
    return np.max(np.abs(q - massless_piston(t))), q[-1]


def test_implicit_coupling_follows_the_massless_piston(implicit, implicit_400):
    """Within 3 %: the acoustic load overestimates the gas's by 2.1 % at the start (the shock
    relation gives 13.08 m/s for the 5 kPa step, the acoustic 13.36 m/s), less as the spring takes
    over; the piston's own inertia (m / (rho c A) = 1 us) is negligible.

    At 400 particles: the wall pressure is read from the gas within ~h of the wall, and in the
    compression wave leaving the suddenly pushed piston it exceeds every particle's; at 200 particles (h =
    6.5 mm) it puts the piston 0.714 mm (3.4 %) ahead of the massless solution, at 400 0.200 mm
    (measured, docs/measurements/hard.md "Fluid weaknesses" 7). The test asserts both that the 400-particle
    run is within 3 % and that the error at least halves from 200 to 400 particles."""
    reference_end = massless_piston(2.0e-3)
    coarse, _ = massless_error(implicit[1])
    fine, q_end = massless_error(implicit_400[1])
    assert fine < 0.03 * reference_end
    assert q_end == pytest.approx(reference_end, rel=0.03)
    assert fine < 0.5 * coarse


def test_explicit_staggering_at_ratio_10_is_stopped_with_the_added_mass_message(tmp_path):
    with pytest.raises(DivergenceError) as info:
        run_case("light_piston", tmp_path, "coupling.strategy=serial_staggered")
    text = str(info.value)
    assert "coupling instability" in text and "added-mass instability" in text
    assert "rho c A H / m = 10 " in text
    assert "coupling.strategy: implicit" in text and "smaller coupling.step" in text
    with h5py.File(tmp_path / "light_piston.h5", "r") as f:
        assert not f.attrs["complete"] and "added-mass" in f.attrs["reason"]
        steps = f.attrs["steps_done"]
        assert 0 < steps < 50  # stopped within a few steps of the onset, not at the end
        for group in ("interface", "energy", "diagnostics/fluid", "diagnostics/structure"):
            for name, data in f[group].items():
                if isinstance(data, h5py.Dataset):
                    assert np.all(np.isfinite(data[()])), f"{group}/{name}"


def test_explicit_staggering_with_a_heavy_piston_is_sound(tmp_path):
    mass = ADDED_MASS / 1e-3
    summary, res, scenario = run_case(
        "light_piston", tmp_path, "coupling.strategy=serial_staggered", f"structure.parameters.mass={mass}"
    )
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_impermeable(res, scenario)
    assert_ordered(res)
    # from rest under 50 N: q <= F t^2 / (2 m) at most (the gas only holds it back)
    assert_bounded(res, 0.0, NET_FORCE * 2e-3**2 / (2 * mass))
    assert_energy_balance(summary, "serial_staggered")
