"""Helpers shared by the scene tests (a uniquely named module: the test folders are not packages)."""

from pathlib import Path

import numpy as np

from cosim.scenario import load_scenario
from fluid import FluidConfig, GasRegion

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
RIGID = ROOT / "scenarios" / "shock_tube_rigid.yaml"
#: the seed's fluid effects, as its scenario names them
SEED_EFFECTS = {"artificial_viscosity": {}, "mirror_particles": {}, "variable_smoothing_length": {}}
#: a short, coarse seed: 200 particles, 60 coupling steps (the shock is still far from the piston)
SHORT = ("end_time=6.0e-4", "fluid.n_particles=200", "output.snapshot_times=[6.0e-4]")


def seed(*overrides):
    return load_scenario(SEED, [*SHORT, *overrides])


def rigid(*overrides):
    return load_scenario(RIGID, [*SHORT, *overrides])


def isothermal_column(n: int, g: float, c_t2: float = 1.0, rho_bottom: float = 1.0, length: float = 1.0):
    """Regions of one particle each, of equal mass, holding the isothermal hydrostatic column.

    dp/dx = rho g with p = rho c_T^2 gives rho(x) = rho_bottom exp(-k x), k = -g / c_T^2.  Each
    region gets the column's mass between its ends, so it holds exactly one equal-mass particle
    (at its centre), with the region's mean density and the isothermal pressure rho c_T^2.
    """
    k = -g / c_t2
    mass = rho_bottom / k * (1.0 - np.exp(-k * length))
    edges = -np.log(1.0 - k * mass * np.arange(n + 1) / n / rho_bottom) / k
    edges[0], edges[-1] = 0.0, length
    regions = []
    for a, b in zip(edges[:-1], edges[1:]):
        rho = mass / n / (b - a)
        regions.append(GasRegion(float(a), float(b), rho, 0.0, rho * c_t2))
    return tuple(regions), k


def column_config(n, g, effects):
    regions, _ = isothermal_column(n, g)
    return FluidConfig(regions=regions, n_particles=n, effects=effects)
