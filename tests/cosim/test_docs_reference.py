"""The docs' generated parts (scenario, study, CLI, FMU and results references) are what the code writes today."""

import importlib.util

import pytest
from cosim_testing import ROOT

_spec = importlib.util.spec_from_file_location("regenerate_docs", ROOT / "tools" / "regenerate_docs.py")
regenerate_docs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(regenerate_docs)

DOCS = sorted((ROOT / "docs").rglob("*.md"))


def _where_generated():
    """generated part -> the documents holding it"""
    found = {}
    for path in DOCS:
        for name, body in regenerate_docs.generated_parts(path.read_text()):
            found.setdefault(name, []).append((path, body))
    return found


@pytest.mark.parametrize("name", sorted(regenerate_docs.PARTS))
def test_each_generated_part_of_the_docs_is_the_generated_one(name, project_fmus):
    (place,) = _where_generated().get(name, [None])
    assert place is not None, f"no document holds the generated part {name!r}"
    path, body = place
    assert body == regenerate_docs.PARTS[name]() + "\n", (
        f"{path.relative_to(ROOT)} is stale: run `python tools/regenerate_docs.py`"
    )


def test_every_generated_part_a_document_names_has_a_generator():
    assert set(_where_generated()) <= set(regenerate_docs.PARTS)


def test_every_option_a_scenario_can_set_is_in_the_reference():
    from cosim.acceleration import ACCELERATIONS
    from cosim.scenario import reference_table
    from cosim.strategies import STRATEGIES

    keys = {row.split("`")[1] for row in reference_table().splitlines()[2:]}
    for cls in STRATEGIES.values():
        assert {f"coupling.{key}" for key in cls.options} <= keys, cls.name
    for cls in ACCELERATIONS.values():
        assert {f"coupling.acceleration.{key}" for key in cls.options} <= keys, cls.name
