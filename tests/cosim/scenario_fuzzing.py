"""Hostile scenarios for property-based tests: the shipped scenarios mutated by hypothesis.

A case is a shipped scenario whose mapping is mutated (keys deleted, renamed, retyped, nested;
values of every type; NaN, infinities and huge numbers where numbers are; control characters and
lone surrogates where strings are), written as YAML text that may be mutated again (tags, complex
keys, merge keys, anchors and alias bombs, deep nesting, bytes that are not UTF-8), with ``--set``
strings built the same way. :func:`outcome` loads it as ``cosim run`` does and names what came of
it: accepted, or refused with a :class:`cosim.errors.ScenarioError` (or another documented
:class:`cosim.errors.CosimError` of the plan); anything else is raised.

The test suite draws ~200 cases (``tests/cosim/test_scenario_fuzz.py``), the benchmark
``benchmarks/cosim/fuzz_scenarios.py`` 5000.
"""

from __future__ import annotations

import copy
import datetime
import math
from pathlib import Path

import yaml
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in (ROOT / "scenarios").rglob("*.yaml"))

NUMBERS = [
    0,
    -1,
    1,
    2,
    7,
    1e5,
    1.5,
    -0.0,
    1e-320,
    1e-12,
    1e12,
    1e200,
    1e308,
    -1e308,
    1.7e308,
    -1.7e308,
    math.nan,
    math.inf,
    -math.inf,
    2**31,
    2**53 + 1,
    2**63,
    10**400,
    -(10**30),
]
TEXTS = [
    "",
    "x",
    "piston",
    "fixed",
    "builtin",
    "c_structure",
    "none",
    "s",
    "F",
    "force",
    "a\x00b",
    "\x1b[2J",
    "\ud800",
    "ü€𝄞",
    "../../etc/passwd",
    "nope.fmu",
    "/",
    "x" * 5000,
    "1e5",
    "null",
    "~",
    "true",
]
OTHERS = [
    None,
    True,
    False,
    [],
    {},
    [1, 2],
    {"a": 1},
    [{"x": 1}],
    {"a": {"b": {"c": None}}},
    datetime.date(2001, 12, 14),
    b"\xff\xfe",
]
VALUES = NUMBERS + TEXTS + OTHERS

#: YAML text put in place of a value: tags, anchors, complex and merge keys, deep nesting, bombs
YAML_SNIPPETS = [
    "!!binary aGVsbG8=",
    "!!python/object:os.system ls",
    "!!set {a, b}",
    "!custom 3",
    "!!timestamp 2001-02-30",
    "!!float nan",
    "!!int 0x1F",
    "!!str 12",
    "2001-12-14",
    "0o17",
    "0x1F",
    "1_000",
    ".inf",
    "-.inf",
    ".NaN",
    "{? [a, b] : 1}",
    "{<<: {x: 1}, y: 2}",
    "[&a x, *a, *a]",
    "*undefined",
    "&a [*a]",
    "'\\x00'",
    '"\\u0000"',
    '"\\ud800"',
    "[" * 40 + "]" * 40,
    "{a: " * 40 + "1" + "}" * 40,
    "9" * 5000,
    "{a: 1, a: 2}",
    "|\n  multi\n  line",
    "[1, 2",
    "{: 1}",
    "? a\n: b",
]
BOMB = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n" for i in range(1, 9)
)

SET_KEYS = [
    "fluid.n_particles",
    "fluid.regions[0].rho",
    "fluid.regions.rho",
    "fluid.regions[9].p",
    "coupling.step",
    "structure.parameters.mass",
    "structure.variables.force",
    "structure.variables.displacement",
    "end_time",
    "start_time",
    "fluid.effects",
    "fluid.effects.artificial_viscosity.a",
    "output.file",
    "piston.area",
    "fluid[0]",
    "a..b",
    "[0]",
    "",
    "name.x",
    "coupling.guard.max_force",
    "fluid.tube.x_right",
    "structure.fmu",
    "coupling.strategy",
    "output.snapshot_times[0]",
    "²",
    "fluid.regions[0].x_end",
]


def load_shipped(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def key_paths(data, prefix=()):
    """Every path of keys and list indices in ``data``, parents before children."""
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for key, value in items:
        path = prefix + (key,)
        yield path
        yield from key_paths(value, path)


def _parent(data, path):
    node = data
    for key in path[:-1]:
        node = node[key]
    return node


def _value(draw, values):
    """A fresh copy of one of ``values`` (a later mutation must not change the pool)."""
    return copy.deepcopy(draw(st.sampled_from(values)))


@st.composite
def mutated_mapping(draw):
    """A shipped scenario's mapping after 1-4 mutations."""
    data = load_shipped(draw(st.sampled_from(SHIPPED)))
    for _ in range(draw(st.integers(1, 4))):
        paths = list(key_paths(data))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _parent(data, path), path[-1]
        op = draw(st.sampled_from(["delete", "rename", "retype", "nest", "number", "text"]))
        if op == "delete":
            del parent[key]
        elif op == "rename" and isinstance(parent, dict):
            parent[_value(draw, TEXTS + [str(key) + "s", str(key).upper(), 3, None, 1.5])] = parent.pop(key)
        elif op == "nest":
            parent[key] = draw(st.sampled_from([{key: parent[key]}, [parent[key]], {"<<": parent[key]}]))
        elif op == "number":
            parent[key] = _value(draw, NUMBERS)
        elif op == "text":
            parent[key] = _value(draw, TEXTS)
        else:
            parent[key] = _value(draw, VALUES)
    return data


def _dump(data) -> str | None:
    try:
        return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
    except yaml.YAMLError:
        return None  # a value YAML cannot write (a lone surrogate): the mapping goes in as data


@st.composite
def hostile_case(draw):
    """``(text bytes or None, mapping, --set strings)``: text None means the mapping is given as data."""
    data = draw(mutated_mapping())
    text = _dump(data)
    if text is not None and draw(st.booleans()):
        lines = text.splitlines()
        k = draw(st.integers(0, max(0, len(lines) - 1)))
        kind = draw(st.sampled_from(["snippet", "bomb", "latin1", "control", "anchor", "truncate"]))
        if kind == "snippet" and lines and ":" in lines[k]:
            key = lines[k].split(":", 1)[0]
            lines[k] = f"{key}: {draw(st.sampled_from(YAML_SNIPPETS))}"
        elif kind == "bomb":
            lines = BOMB.splitlines() + [f"description: *l{draw(st.integers(0, 8))}"] + lines
        elif kind == "anchor" and lines and ":" in lines[k]:
            key = lines[k].split(":", 1)[0]
            lines.insert(0, "base: &base {x_start: 0.0, x_end: 0.5, rho: 1.0, p: 1.0e5}")
            lines[k + 1] = f"{key}: *base"
        elif kind == "truncate":
            lines = lines[:k]
        text = "\n".join(lines) + "\n"
        raw = text.encode("utf-8", "surrogatepass")
        if kind == "latin1":
            raw = raw.replace(b"e", b"\xe9", 1)
        elif kind == "control":
            at = draw(st.integers(0, len(raw)))
            raw = raw[:at] + draw(st.sampled_from([b"\x00", b"\x01", b"\x1b", b"\x7f", b"\xff", b"\t"])) + raw[at:]
    else:
        raw = None if text is None else text.encode("utf-8")
    sets = []
    for _ in range(draw(st.integers(0, 3))):
        key = draw(st.sampled_from(SET_KEYS))
        value = draw(
            st.sampled_from(
                YAML_SNIPPETS + [str(v) for v in NUMBERS] + TEXTS[:12] + ["", "null", "{}", "[]", "=", "a=b"]
            )
        )
        sets.append(f"{key}={value}" if draw(st.integers(0, 9)) else key)
    return raw, data, sets


def outcome(raw, data, sets, tmp_dir: Path, plan: bool = True) -> str:
    """Load a case as ``cosim run`` does and return ``accepted``, ``ScenarioError`` or the name of
    another :class:`CosimError`; any other exception propagates (that is the test's failure)."""
    from cosim.errors import CosimError, ScenarioError
    from cosim.plan import build_plan
    from cosim.scenario import load_scenario, resolve_data

    try:
        if raw is None:
            scenario = resolve_data(data, sets, "fuzz", base_dir=ROOT / "scenarios")
        else:
            path = tmp_dir / "case.yaml"
            path.write_bytes(raw)
            scenario = load_scenario(path, sets)
        # what every accepted scenario goes through: its record, its hash, its resolution again
        assert resolve_data(scenario.mapping(), (), "again", scenario.base_dir).digest == scenario.digest
        scenario.to_yaml()
        if plan:
            build_plan(scenario, build=False).close()
    except ScenarioError as exc:
        assert exc.problems and all(isinstance(p, str) and p for p in exc.problems)
        return "ScenarioError"
    except CosimError as exc:
        return type(exc).__name__
    return "accepted"
