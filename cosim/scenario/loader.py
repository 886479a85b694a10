"""Reading scenario files: YAML with duplicate-key detection, ``--set`` overrides, resolution.

I/O stays here, at the edge: :mod:`.schema`, :mod:`.rules` and :mod:`.setup` only see plain data.
"""

from __future__ import annotations

import copy
import os
import re
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import yaml

from .. import key_path
from ..errors import ScenarioError
from ..spec import resolve
from . import package, planar_options, rules, schema
from .setup import Scenario, build_scenario

#: the largest scenario document (file or --set value): scenarios are a few kilobytes
MAX_DOCUMENT_BYTES = 1_000_000
#: the deepest nesting of mappings and lists; a scenario's keys are at most 6 levels deep
MAX_NESTING = 32
#: the most values a document may hold once its aliases are expanded (the schema reads each)
MAX_VALUES = 100_000


class _Loader(yaml.SafeLoader):
    """SafeLoader that records duplicate keys and reads 1e5 as a number (YAML 1.2 floats)."""

    duplicates: list[tuple[Any, int, int]]  #: (key, its first line, the line repeating it)
    problems: list[str]


# YAML 1.1 (PyYAML) needs a dot in a float: '1e5' would be the *string* "1e5".
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d[\d_]*)?(?:\.\d*)?[eE][-+]?\d+$"),
    list("-+0123456789."),
)

_MERGE_TAG = "tag:yaml.org,2002:merge"


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    # duplicates among the mapping's own keys only: a merge key (<<: *base) brings in defaults
    # that the mapping's own keys override, as YAML defines it
    own = [key_node for key_node, _ in node.value if key_node.tag != _MERGE_TAG]
    loader.flatten_mapping(node)
    mapping: dict[Any, Any] = {}
    lines: dict[Any, int] = {}
    own_lines: dict[Any, int] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        line = key_node.start_mark.line + 1
        try:
            hash(key)
        except TypeError:
            loader.problems.append(f"line {line}: a key that is a {type(key).__name__}; allowed: a name")
            continue
        if key_node in own:
            if key in own_lines:
                loader.duplicates.append((key, own_lines[key], line))
            own_lines[key] = line
        mapping[key] = loader.construct_object(value_node, deep=deep)
        lines[key] = line
    return mapping


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text: str, source: str = "scenario") -> Any:
    """Parse a YAML document (an empty one is ``{}``); duplicate keys and syntax errors raise
    :class:`ScenarioError`."""
    data = _parse_value(text, source)
    return {} if data is None else data


def _parse_value(text: str, source: str) -> Any:
    """Parse YAML text as it stands: ``null`` (or nothing) is ``None``.

    A document over :data:`MAX_DOCUMENT_BYTES`, nested deeper than :data:`MAX_NESTING` or
    holding more than :data:`MAX_VALUES` values with its aliases expanded is refused before
    anything reads it."""
    if len(text) > MAX_DOCUMENT_BYTES:
        raise ScenarioError([f"a document of {len(text)} characters; allowed: at most {MAX_DOCUMENT_BYTES}"], source)
    try:
        _check_nesting(text, source)
        loader = _Loader(text)
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_problem(exc)], source) from None
    loader.duplicates, loader.problems = [], []
    try:
        data = loader.get_single_data()
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:
        # a constructor's own failure (a timestamp 2001-02-30, an integer of 5000 digits) is the text's
        raise ScenarioError([_yaml_problem(exc)], source) from None
    finally:
        loader.dispose()
    if loader.problems:
        raise ScenarioError(loader.problems, source)
    if loader.duplicates:
        raise ScenarioError(
            [
                f"{key}: duplicate key (lines {a} and {b}); the later value would silently win"
                for key, a, b in loader.duplicates
            ],
            source,
        )
    check_size(data, source)
    return data


def _yaml_problem(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return f"not valid YAML: {text[:300]}"


def _check_nesting(text: str, source: str) -> None:
    """Refuse a document nested deeper than :data:`MAX_NESTING` (PyYAML composes recursively)."""
    depth = 0
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_NESTING:
                mark = event.start_mark  # a parser's events carry their marks
                line = mark.line + 1 if mark is not None else "?"
                raise ScenarioError(
                    [f"line {line}: nested {depth} levels deep; allowed: at most {MAX_NESTING}"], source
                )
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def check_size(data: Any, source: str = "scenario") -> None:
    """Refuse data nested deeper than :data:`MAX_NESTING` or holding more than :data:`MAX_VALUES`
    values, counting a value each time it is reached (a YAML alias, a shared or recursive object).

    Reading stops at the limit, so an alias bomb or a recursive list costs at most that much."""
    count, stack = 0, [(data, 1)]  # (a value, its depth)
    while stack:
        value, depth = stack.pop()
        count += 1
        if count > MAX_VALUES:
            raise ScenarioError(
                [
                    f"<top level>: more than {MAX_VALUES} values once its aliases are expanded; "
                    "allowed: at most that many (an alias bomb?)"
                ],
                source,
            )
        if isinstance(value, (Mapping, list, tuple)):
            if depth > MAX_NESTING:
                raise ScenarioError(
                    [
                        f"<top level>: nested more than {MAX_NESTING} levels deep (or recursive: "
                        f"an alias inside itself); allowed: at most {MAX_NESTING}"
                    ],
                    source,
                )
            items = value.values() if isinstance(value, Mapping) else value
            stack.extend((item, depth + 1) for item in items)


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``'a.b[0].c=value'`` -> (``['a', 'b', 0, 'c']``, value read with YAML scalar rules); a key
    holding dots or brackets is written in double quotes (:mod:`cosim.key_path`)."""
    try:
        parts, raw = key_path.parse_assignment(text)
    except key_path.KeyPathError as exc:
        raise ScenarioError([f"--set {text!r}: {exc}"], "--set") from None
    # null means what it means in a file (an effect off, a guard test disabled), never an empty mapping
    value = _parse_value(raw, f"--set {_dotted(parts)}") if raw.strip() else None
    return parts, value


def apply_override(data: dict[str, Any], parts: Sequence[str | int], value: Any) -> None:
    """Set ``data[parts...] = value``, creating mappings on the way; list indices must exist."""
    node: Any = data  # a dict or a list: the checks below refuse a key that does not fit it
    for i, part in enumerate(parts):
        where = _dotted(parts[:i]) or "<top level>"
        if isinstance(part, int) and not isinstance(node, list):
            raise ScenarioError(
                [f"--set {_dotted(parts)}: {where} is not a list; allowed: a key name after {where}"], "--set"
            )
        if isinstance(part, int) and part >= len(node):
            raise ScenarioError(
                [
                    f"--set {_dotted(parts)}: no item [{part}] at {where} (a list of {len(node)}); "
                    f"allowed: [0] .. [{len(node) - 1}]"
                    if node
                    else f"--set {_dotted(parts)}: no item [{part}] at {where} (an empty list)"
                ],
                "--set",
            )
        if not isinstance(part, int) and not isinstance(node, dict):
            raise ScenarioError(
                [f"--set {_dotted(parts)}: {where} is a list; allowed: one of its items, e.g. {where}[0].{part}"],
                "--set",
            )
        if i == len(parts) - 1:
            node[part] = value
            return
        child = node[part] if isinstance(part, int) else node.get(part)
        if not isinstance(child, (dict, list)):
            child = node[part] = [] if isinstance(parts[i + 1], int) else {}
        node = child


def _dotted(parts: Sequence[str | int]) -> str:
    return key_path.format_path(parts)


def _derived_defaults(data: Any) -> None:
    """Defaults that depend on other keys, applied before validation (see the schema docs)."""
    fluid = data.get("fluid") if isinstance(data, dict) else None
    if not isinstance(fluid, dict):
        return
    if fluid.get("dimension") == 2:
        # the planar gas is a square lattice: equal spacing is what it computes
        fluid.setdefault("spacing", planar_options.FIXED_OPTIONS["spacing"])
    coupling = data.setdefault("coupling", {})
    if isinstance(coupling, dict) and "strategy" not in coupling:
        rigid = "piston" not in (fluid.get("left"), fluid.get("right"))
        coupling["strategy"] = "fluid_only" if rigid else "serial_staggered"


def resolve_data(
    data: Any,
    overrides: Iterable[str] = (),
    source: str = "scenario",
    base_dir: str | os.PathLike[str] | None = None,
    path: Path | None = None,
) -> Scenario:
    """Apply overrides, check everything, return the typed :class:`Scenario` or raise with all problems."""
    if isinstance(data, dict):
        check_size(data, source)  # before anything walks it: an alias bomb, a recursive list
    data = package.expand_system(copy.deepcopy(data), base_dir)
    if not isinstance(data, dict):
        raise ScenarioError([f"<top level>: expected a mapping of sections, got {type(data).__name__}"], source)
    for text in overrides:
        apply_override(data, *parse_override(text))
    _derived_defaults(data)
    resolved, problems = resolve(schema.SCENARIO, data, source)
    if problems:
        raise ScenarioError(problems, source)
    assert isinstance(resolved, dict), "the schema resolves a mapping wherever it finds no problem"
    rules.check_scenario(resolved, problems)
    if problems:
        raise ScenarioError(problems, source)
    return build_scenario(resolved, source, base_dir, path)


def read_scenario_file(path: str | os.PathLike[str]) -> Any:
    """A scenario file's mapping as written (parsed, not yet resolved); an SSP package, or a file
    naming one (``system``), as the mapping of its scene (:mod:`.package`)."""
    path = Path(path)
    if package.is_package_path(path):
        return package.expand_system({"system": path.name}, path.parent)
    return package.expand_system(parse_yaml(read_text(path), str(path)), path.parent)


def read_text(path: Path) -> str:
    """A YAML file's text: UTF-8, at most :data:`MAX_DOCUMENT_BYTES`; any failure is a ScenarioError."""
    try:
        if not path.is_file():
            raise ScenarioError([f"no such file: {path}"], str(path))
        with open(path, "rb") as handle:
            raw = handle.read(MAX_DOCUMENT_BYTES + 1)
    except OSError as exc:
        raise ScenarioError([f"cannot read {path}: {exc.strerror or exc}"], str(path)) from None
    if len(raw) > MAX_DOCUMENT_BYTES:
        raise ScenarioError(
            [f"a file of more than {MAX_DOCUMENT_BYTES} bytes; allowed: at most that (a scenario is a few kilobytes)"],
            str(path),
        )
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError(
            [
                f"line {line}: the byte {raw[exc.start : exc.start + 1]!r} is not UTF-8 (a Latin-1 file?); "
                "allowed: UTF-8 text (save the file as UTF-8)"
            ],
            str(path),
        ) from None


def load_scenario(path: str | os.PathLike[str], overrides: Iterable[str] = ()) -> Scenario:
    """Read, override and resolve a scenario file."""
    path = Path(path)
    return resolve_data(read_scenario_file(path), overrides, str(path), path.parent, path)
