"""The schema nodes and the validator (:mod:`cosim.spec`)."""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Protocol

from ..key_path import quote_key


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


class _Absent:
    def __repr__(self) -> str:
        return "ABSENT"


REQUIRED = _Required()  #: the key must be given
ABSENT = _Absent()  #: no default: the key is left out of the resolved dict when not given
Absent = _Absent  #: the type of :data:`ABSENT` (in annotations: ``dict[str, Any] | Absent``)

_TYPE_NAMES = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}
#: the largest integer a scenario may give: every integer up to it is exact as a float (JSON, YAML's
#: 1e5, the FMI Real parameters), and a count beyond it cannot be meant
MAX_INTEGER = 2**53


def describe(value: object) -> str:
    """Short, readable rendering of a user value for messages (never fails, never long)."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 190:
        try:
            return f"an integer of {len(str(abs(value)))} digits"
        except ValueError:  # beyond Python's limit on converting integers to text
            return "an integer of thousands of digits"
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001 - a value whose repr fails is still described
        text = f"<{type(value).__name__}>"
    return text if len(text) <= 60 else text[:57] + "..."


def text_problem(value: str) -> str | None:
    """Why a string cannot be used as text (names, FMU parameters, HDF5 attributes), or None."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        return "is not valid Unicode text (a lone surrogate)"
    bad = next((c for c in value if (ord(c) < 32 and c not in "\t\n\r") or ord(c) == 127), None)
    if bad is not None:
        return f"contains the control character U+{ord(bad):04X}"
    return None


def number_problem(value: float) -> str | None:
    """Why a YAML number cannot be used as one (NaN, infinite, too large to be a float), or None."""
    if isinstance(value, float):
        return None if math.isfinite(value) else "is not finite"
    if abs(value) > MAX_INTEGER:
        return f"is too large (at most {MAX_INTEGER} in magnitude)"
    return None


def join_path(path: str, key: str | int) -> str:
    """``path`` and one more key or index, as :mod:`cosim.key_path` writes it (``"mass1.m"`` quoted)."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{quote_key(key)}" if path else quote_key(key)


class Problems(list[str]):
    """One readable line per problem: ``'<key path>: <value> <what is wrong>; allowed: ...'``."""

    def add(self, path: str, message: str) -> None:
        self.append(f"{path or '<top level>'}: {message}")


class Node(Protocol):
    """A schema node: its default (:data:`REQUIRED`, :data:`ABSENT` or a value), its meaning, and
    ``check``: the resolved value (a user's YAML value, checked, defaults filled) or :data:`ABSENT`
    with the problems added."""

    @property
    def default(self) -> Any: ...
    @property
    def doc(self) -> str: ...
    def check(self, value: Any, path: str, problems: Problems) -> Any: ...


@dataclass(frozen=True)
class Scalar:
    """A single value. ``kind`` is float, int, str or bool; ints are accepted for floats.

    ``low``/``high`` bound the value (``low_open``/``high_open`` make the bound strict);
    ``choices`` restricts it to a set; ``nullable`` admits ``null``; ``nonempty`` refuses ``""``
    (a name that must name something).
    """

    kind: type
    default: Any = REQUIRED
    doc: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[Any, ...] | None = None
    nullable: bool = False
    unit: str = ""
    nonempty: bool = False

    def allowed(self) -> str:
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        else:
            text = _TYPE_NAMES[self.kind]
            bounds = []
            if self.low is not None:
                bounds.append(f"{'>' if self.low_open else '>='} {self.low:g}")
            if self.high is not None:
                bounds.append(f"{'<' if self.high_open else '<='} {self.high:g}")
            if bounds:
                text += " " + " and ".join(bounds)
        if self.nonempty:
            text = "a non-empty string" if text == _TYPE_NAMES[str] else text
        if self.nullable:
            text += " (or null)"
        return text

    def check(self, value: Any, path: str, problems: Problems) -> Any:
        if value is None:
            if self.nullable:
                return None
            problems.add(path, f"null is not allowed; allowed: {self.allowed()}")
            return ABSENT
        ok_type = isinstance(value, self.kind) and not (self.kind is not bool and isinstance(value, bool))
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if number and self.kind in (int, float):
            trouble = number_problem(value)
            if trouble:
                problems.add(path, f"{describe(value)} {trouble}; allowed: {self.allowed()}")
                return ABSENT
            if self.kind is float:
                value, ok_type = float(value), True
            elif isinstance(value, float) and value.is_integer():  # 1e5 is a count as YAML users write it
                value, ok_type = int(value), True
            elif isinstance(value, float):
                problems.add(path, f"{describe(value)} is not a whole number; allowed: {self.allowed()}")
                return ABSENT
        if not ok_type:
            hint = ""
            if self.kind is float and isinstance(value, str):
                hint = " (write numbers without quotes, e.g. 1.0e5)"
            problems.add(path, f"{describe(value)} is {type(value).__name__}, expected {self.allowed()}{hint}")
            return ABSENT
        if self.kind is str and self.nonempty and not value:
            problems.add(path, f"an empty name is not allowed; allowed: {self.allowed()}")
            return ABSENT
        if self.kind is str and text_problem(value):
            problems.add(path, f"{describe(value)} {text_problem(value)}; allowed: {self.allowed()} of printable text")
            return ABSENT
        if self.choices is not None and value not in self.choices:
            near = difflib.get_close_matches(str(value), [str(c) for c in self.choices], n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            problems.add(path, f"{describe(value)} is not allowed; allowed: {self.allowed()}{hint}")
            return ABSENT
        if self.kind in (float, int):
            too_low = self.low is not None and (value <= self.low if self.low_open else value < self.low)
            too_high = self.high is not None and (value >= self.high if self.high_open else value > self.high)
            if too_low or too_high:
                problems.add(path, f"{describe(value)} is out of range; allowed: {self.allowed()}")
                return ABSENT
        return value


@dataclass(frozen=True)
class ListOf:
    """A list of items sharing one schema; ``min_items``/``max_items`` bound its length."""

    item: Node
    default: Any = REQUIRED
    doc: str = ""
    min_items: int = 0
    max_items: int | None = None
    scalar_ok: bool = False  # a lone scalar is read as a one-element list

    def check(self, value: Any, path: str, problems: Problems) -> list[Any] | Absent:
        if self.scalar_ok and not isinstance(value, (list, tuple)) and value is not None:
            value = [value]
        if not isinstance(value, (list, tuple)):
            problems.add(path, f"{describe(value)} is {type(value).__name__}, expected a list")
            return ABSENT
        if len(value) < self.min_items or (self.max_items is not None and len(value) > self.max_items):
            span = f"at least {self.min_items}" if self.max_items is None else f"{self.min_items}..{self.max_items}"
            problems.add(path, f"a list of {len(value)} item(s); allowed: {span} item(s)")
            return ABSENT
        out = [check_node(self.item, v, join_path(path, i), problems) for i, v in enumerate(value)]
        return ABSENT if any(v is ABSENT for v in out) else out


@dataclass(frozen=True)
class Section:
    """A mapping with known keys. ``default={}`` makes a whole section optional (defaults filled).

    ``variants[value of the key chooser]`` adds the keys that value takes (e.g. the options of
    the coupling strategy named by ``strategy``); ``post(resolved, path, problems)`` checks
    relations between keys and runs only when every key was valid.
    """

    fields: Mapping[str, Node]
    default: Any = REQUIRED
    doc: str = ""
    post: Callable[[dict[str, Any], str, Problems], object] | None = None
    chooser: str | None = None
    variants: Mapping[str, Mapping[str, Node]] = field(default_factory=dict)

    def check(self, value: Any, path: str, problems: Problems) -> dict[str, Any] | Absent:
        value = _mapping(value, path, problems)
        if isinstance(value, Absent):
            return ABSENT
        out: dict[str, Any] = {}
        problems_before = len(problems)
        self._fill(self.fields, value, path, problems, out)
        fields: dict[str, Node | None] = dict(self.fields)
        if self.chooser is not None and len(problems) == problems_before:
            chosen = out.get(self.chooser)
            extra = self.variants.get(chosen, {}) if isinstance(chosen, str) else {}
            self._fill(extra, value, path, problems, out)
            fields.update(extra)
        elif self.chooser is not None:
            # the key choosing the extra keys was invalid: do not call the rest unknown
            fields.update({k: None for k in value})
        valid = list(fields)
        for key in value:
            if key not in fields:
                near = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.6)
                hint = f"did you mean {near[0]!r}? " if near else ""
                problems.add(
                    join_path(path, key),
                    f"unknown key (value {describe(value[key])}); {hint}allowed keys: {', '.join(valid)}",
                )
        if self.post is not None and len(problems) == problems_before:
            self.post(out, path, problems)
        return out

    @staticmethod
    def _fill(
        fields: Mapping[str, Node], value: Mapping[str, Any], path: str, problems: Problems, out: dict[str, Any]
    ) -> None:
        for key, node in fields.items():
            sub = join_path(path, key)
            if key in value:
                resolved = check_node(node, value[key], sub, problems)
            else:
                default = node.default
                if default is REQUIRED:
                    problems.add(sub, f"missing; expected {_expected(node)}")
                    continue
                if default is ABSENT:
                    continue
                resolved = None if default is None else check_node(node, _copy(default), sub, problems)
            if resolved is not ABSENT:
                out[key] = resolved


@dataclass(frozen=True)
class MapOf:
    """A mapping with free keys (e.g. an FMU's parameters under their own names)."""

    value: Node
    default: Any = REQUIRED
    doc: str = ""
    keys: Callable[[Mapping[str, Any]], Iterable[str] | None] | None = (
        None  # keys(resolved_parent) -> allowed names, or None for any
    )

    def check(self, value: Any, path: str, problems: Problems) -> dict[str, Any] | Absent:
        value = _mapping(value, path, problems)
        if isinstance(value, Absent):
            return ABSENT
        out: dict[str, Any] = {}
        for key, item in value.items():
            trouble = f"is {type(key).__name__}" if not isinstance(key, str) else text_problem(key)
            if trouble:
                problems.add(join_path(path, describe(key)), f"the key {trouble}; allowed: a name (printable text)")
                continue
            resolved = check_node(self.value, item, join_path(path, key), problems)
            if resolved is not ABSENT:
                out[key] = resolved
        return out


@dataclass(frozen=True)
class Toggle:
    """An optional sub-section: absent/``false``/``null`` = off (left out); ``true``/mapping = on."""

    section: Section
    default: Any = ABSENT
    doc: str = ""

    def check(self, value: Any, path: str, problems: Problems) -> dict[str, Any] | Absent:
        if value is False or value is None:
            return ABSENT
        if value is True:
            value = {}
        return self.section.check(value, path, problems)


@dataclass(frozen=True)
class Any_:
    """Any YAML value, passed through unchecked (used for free-form FMU parameter values)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, value: Any, path: str, problems: Problems) -> Any:
        return value


@dataclass(frozen=True)
class ParameterValue:
    """The value of an FMU parameter under its own name: a number, an integer, true/false or a
    string; the FMU's description decides which (checked against it when the plan is built).
    ``null`` leaves the parameter unset (the FMU's own start value applies)."""

    default: Any = REQUIRED
    doc: str = ""

    ALLOWED = "a finite number, an integer, true or false, or a string"

    def check(self, value: Any, path: str, problems: Problems) -> bool | int | float | str | Absent:
        if value is None:
            return ABSENT  # not set, as null means for any key
        if isinstance(value, bool):
            return value
        if isinstance(value, (int, float)):
            trouble = number_problem(value)
        elif isinstance(value, str):
            trouble = text_problem(value)
        else:
            trouble = f"is {type(value).__name__}"
        if trouble:
            problems.add(path, f"{describe(value)} {trouble}; allowed: {self.ALLOWED}")
            return ABSENT
        return value


def _mapping(value: Any, path: str, problems: Problems) -> Mapping[Any, Any] | Absent:
    """``value`` as a mapping (``null`` is an empty one), or ``ABSENT`` with the problem added."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        problems.add(path, f"{describe(value)} is {type(value).__name__}, expected a mapping of keys")
        return ABSENT
    return value


def _copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def _expected(node: Node) -> str:
    if isinstance(node, Scalar):
        return node.allowed()
    if isinstance(node, ListOf):
        return "a list"
    return "a mapping"


def check_node(node: Node, value: Any, path: str, problems: Problems) -> Any:
    """Validate ``value`` against ``node``; return the resolved value or ``ABSENT`` on a problem."""
    return node.check(value, path, problems)


def resolve(schema: Section, data: Any, source: str = "scenario") -> tuple[dict[str, Any] | Absent, Problems]:
    """Validate and fill defaults; return ``(resolved_dict, problems)``."""
    problems = Problems()
    out = schema.check(data, "", problems)
    return out, problems
