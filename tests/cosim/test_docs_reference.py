"""The docs' generated parts (the scenario and study references) are what the code generates today."""
import importlib.util

import pytest

from cosim_testing import ROOT

_spec = importlib.util.spec_from_file_location("regenerate_docs", ROOT / "tools" / "regenerate_docs.py")
regenerate_docs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(regenerate_docs)

DOCUMENTED = {"scenario-reference": "docs/readme_cosim.md", "study-reference": "docs/readme_study.md"}


@pytest.mark.parametrize("name", sorted(regenerate_docs.PARTS))
def test_each_generated_part_of_the_docs_is_the_generated_one(name):
    parts = dict(regenerate_docs.generated_parts((ROOT / DOCUMENTED[name]).read_text()))
    assert parts[name] == regenerate_docs.PARTS[name]() + "\n", \
        f"{DOCUMENTED[name]} is stale: run `python tools/regenerate_docs.py`"


def test_every_option_a_scenario_can_set_is_in_the_reference():
    from cosim.acceleration import ACCELERATIONS
    from cosim.scenario import reference_table
    from cosim.strategies import STRATEGIES
    keys = {row.split("`")[1] for row in reference_table().splitlines()[2:]}
    for cls in STRATEGIES.values():
        assert {f"coupling.{key}" for key in cls.options} <= keys, cls.name
    for cls in ACCELERATIONS.values():
        assert {f"coupling.acceleration.{key}" for key in cls.options} <= keys, cls.name
