"""Helpers shared by the SSP tests (a uniquely named module: the test folders are not packages)."""

from __future__ import annotations

import zipfile
from pathlib import Path

from cosim.plan import build_plan
from cosim.scenario import load_scenario
from cosim.ssp import export_plan

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
SEED = SCENARIOS / "seed_piston.yaml"
SEED_C = SCENARIOS / "seed_piston_c_structure.yaml"
RIGID = SCENARIOS / "shock_tube_rigid.yaml"


def export(scenario_file, out, *overrides):
    """Export ``scenario_file`` with ``overrides`` to the package ``out``; return (scenario, package)."""
    scenario = load_scenario(scenario_file, list(overrides))
    plan = build_plan(scenario)
    try:
        return scenario, export_plan(plan, out)
    finally:
        plan.close()


def members(package) -> dict:
    with zipfile.ZipFile(package) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def rewritten(package, out, edit=None, drop=(), add=None) -> Path:
    """A copy of ``package`` at ``out``: ``edit(name, text) -> text`` on its XML files, ``drop`` members
    left out, ``add`` {name: bytes} put in."""
    with zipfile.ZipFile(out, "w") as target:
        for name, data in members(package).items():
            if name in drop:
                continue
            if edit is not None and name.endswith((".ssd", ".ssv")):
                data = edit(name, data.decode()).encode()
            target.writestr(name, data)
        for name, data in (add or {}).items():
            target.writestr(name, data)
    return Path(out)
