"""A small declarative schema language and its validator.

A schema is a tree of nodes: :class:`Scalar` (number, string, boolean, with range or choices),
:class:`Section` (a mapping with known keys), :class:`MapOf` (free keys, one value schema),
:class:`ListOf`, :class:`Toggle` (an optional sub-section switched on by presence, ``true`` or a
mapping, switched off by ``false``/``null``).
A section may take more keys whose schema depends on the value of one of its keys (the options
of the coupling strategy it names): ``chooser`` names that key, ``variants`` maps each of its values
to the extra keys, as data, so the reference lists them too.

:func:`resolve` walks data and schema together, collects *every* problem as one line naming the
key path, the value and what is allowed, fills defaults, and returns a plain ``dict``. It never
stops at the first problem, following the shape of ``fmpy.validation.validate_fmu``.
"""

from .nodes import (
    ABSENT,
    MAX_INTEGER,
    REQUIRED,
    Absent,
    Any_,
    ListOf,
    MapOf,
    Node,
    ParameterValue,
    Problems,
    Scalar,
    Section,
    Toggle,
    check_node,
    describe,
    join_path,
    number_problem,
    resolve,
    text_problem,
)
from .reference import KIND_WORDS, reference_table, walk_docs

__all__ = [
    "ABSENT",
    "Absent",
    "KIND_WORDS",
    "MAX_INTEGER",
    "REQUIRED",
    "Any_",
    "ListOf",
    "MapOf",
    "Node",
    "ParameterValue",
    "Problems",
    "Scalar",
    "Section",
    "Toggle",
    "check_node",
    "describe",
    "join_path",
    "number_problem",
    "reference_table",
    "resolve",
    "text_problem",
    "walk_docs",
]
