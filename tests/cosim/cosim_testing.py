"""Helpers shared by the cosim tests (a uniquely named module: the test folders are not packages)."""

from pathlib import Path

from cosim.scenario import load_scenario

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SOURCES = HERE / "fmu_sources"
SEED = ROOT / "scenarios" / "seed_piston.yaml"
RIGID = ROOT / "scenarios" / "shock_tube_rigid.yaml"


def seed(*overrides):
    return load_scenario(SEED, list(overrides))


def rigid(*overrides):
    return load_scenario(RIGID, list(overrides))
