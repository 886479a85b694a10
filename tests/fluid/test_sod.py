"""Sod's shock tube (Toro's test 1) against the exact Riemann solution."""

import numpy as np
import pytest
from fluid_test_support import SOD_LEFT, SOD_RIGHT, SOD_TIME, assert_physical, sod_config

from fluid import SPHSolver
from fluid.riemann import solve_riemann
from fluid.verification import l1_error

EXACT = solve_riemann(SOD_LEFT, SOD_RIGHT, gamma=1.4)


def sod_l1(n: int, **overrides) -> float:
    solver = SPHSolver(sod_config(n, **overrides))
    solver.advance(SOD_TIME)
    assert_physical(solver)
    fields = solver.fields()
    return l1_error(fields["rho"], EXACT.sample(fields["x"], SOD_TIME).rho)


@pytest.fixture(scope="module")
def convergence():
    return {n: sod_l1(n) for n in (200, 400, 800, 1600)}


@pytest.mark.slow
def test_sod_accuracy_at_400_particles(convergence):
    assert convergence[400] <= 5e-3


@pytest.mark.slow
def test_sod_converges_at_order_08_or_better(convergence):
    ns = np.array(sorted(convergence))
    errors = np.array([convergence[n] for n in ns])
    assert np.all(np.diff(errors) < 0.0)
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert slope >= 0.8
    # and pairwise, so a stall at the finest level cannot hide behind a good average
    pairwise = -np.diff(np.log(errors)) / np.diff(np.log(ns))
    assert np.all(pairwise >= 0.6)


# Bounds: the measured L1 at 400 particles (README, "Sod variants") plus ~20 %.
@pytest.mark.slow
@pytest.mark.parametrize(
    "overrides, bound",
    [
        ({"kernel": "quartic"}, 3.8e-3),
        ({"density": "continuity"}, 1.0e-2),
        ({"density": "normalised"}, 3.2e-3),
        ({"integrator": "ssp_rk3"}, 2.3e-3),
        ({"spacing": "equal_spacing"}, 2.3e-3),
        ({"pair_h": "harmonic"}, 2.5e-3),
        # (25) as printed halves the pair h: doubling h_factor gives back the same neighbours
        ({"pair_h": "eq25", "h_factor": 2.6}, 2.6e-3),
    ],
    ids=lambda o: "-".join(f"{k}={v}" for k, v in o.items()) if isinstance(o, dict) else "",
)
def test_sod_variants_stay_accurate(overrides, bound):
    assert sod_l1(400, **overrides) <= bound
