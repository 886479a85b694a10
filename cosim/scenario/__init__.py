"""Scenario files: the schema, the rules across its sections, loading, ``--set`` overrides, and the
resolved scenario as typed values (:class:`Scenario`; :mod:`.setup`).

``load_scenario(path, overrides)`` and ``resolve_data(mapping, overrides)`` check everything a
scenario says before anything is built, list every problem at once (:class:`cosim.errors.ScenarioError`),
and return a :class:`Scenario` whose frozen parts the rest of ``cosim`` reads.
"""

from .loader import load_scenario, parse_override, parse_yaml, resolve_data
from .schema import SCENARIO, reference_table
from .setup import (
    CouplingSetup,
    FluidSetup,
    GuardSetup,
    Interface,
    OutputSetup,
    ParameterRole,
    Region,
    Scenario,
    StructureSetup,
    Timing,
    dump_yaml,
    scenario_hash,
)

__all__ = [
    "SCENARIO",
    "CouplingSetup",
    "FluidSetup",
    "GuardSetup",
    "Interface",
    "OutputSetup",
    "ParameterRole",
    "Region",
    "Scenario",
    "StructureSetup",
    "Timing",
    "dump_yaml",
    "load_scenario",
    "parse_override",
    "parse_yaml",
    "reference_table",
    "resolve_data",
    "scenario_hash",
]
