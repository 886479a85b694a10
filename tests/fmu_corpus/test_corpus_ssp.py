"""The seed scene with each runnable corpus FMU as the structure, exported as an SSP package and
read back: the same scene, the structure FMU now the package's copy of the file."""

from __future__ import annotations

import pytest
from corpus_testing import MAPPINGS, corpus_scenario

from cosim.plan import build_plan
from cosim.scenario import load_scenario
from cosim.ssp import export_plan


@pytest.mark.parametrize("name", sorted(MAPPINGS))
def test_a_foreign_structure_round_trips_through_a_package(corpus, tmp_path, name):
    original = corpus_scenario(corpus[name], name)
    plan = build_plan(original)
    try:
        package = export_plan(plan, tmp_path / f"{name}.ssp")
    finally:
        plan.close()
    imported = load_scenario(package)
    copy = imported.structure.path
    assert copy != original.structure.path and copy.read_bytes() == original.structure.path.read_bytes()
    expected, got = original.mapping(), imported.mapping()
    expected["structure"]["fmu"] = got["structure"]["fmu"] = "the FMU file"
    assert got == expected
