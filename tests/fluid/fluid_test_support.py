"""Shared set-ups of the fluid tests."""

from __future__ import annotations

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver

SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)
SOD_TIME = 0.15


def sod_config(n: int, **overrides) -> FluidConfig:
    """Toro's test 1 (Sod) on [-0.5, 0.5] with the membrane at 0, rigid walls at the ends."""
    regions = (GasRegion(-0.5, 0.0, *SOD_LEFT), GasRegion(0.0, 0.5, *SOD_RIGHT))
    return FluidConfig(regions=regions, n_particles=n, **overrides)


def fig7_config(n: int = 500, **overrides) -> FluidConfig:
    """The paper's Fig. 7 tube: 1 m, membrane at 0.5 m, rho = 1 / p = 1e5 next to the left end."""
    regions = (GasRegion(0.0, 0.5, 1.0, 0.0, 1e5), GasRegion(0.5, 1.0, 10.0, 0.0, 1e6))
    return FluidConfig(regions=regions, n_particles=n, **overrides)


def assert_physical(solver: SPHSolver) -> None:
    """No particle has left the tube; density, pressure and energy are positive."""
    d = solver.diagnostics()
    assert d["particles_outside"] == 0
    assert d["min_rho"] > 0.0 and d["min_p"] > 0.0 and d["min_e"] > 0.0
    fields = solver.fields()
    assert np.all(np.isfinite(fields["u"]))
