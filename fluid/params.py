"""Parameters declared as data, so registries can be validated, listed and turned into schemas.

Every registered class (kernel, density model, effect, integrator, pair smoothing length) carries
a tuple ``PARAMS`` of :class:`Param`.  :func:`resolve_params` turns a user mapping into a complete,
validated ``dict`` and raises :class:`ConfigError` naming the parameter, the value and what is
allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol, TypeVar


class ConfigError(ValueError):
    """Invalid configuration: the message names the parameter, the value and what is allowed."""


@dataclass(frozen=True)
class Param:
    """One declared parameter of a registered component.

    Attributes
    ----------
    name : str
    kind : type
        ``float``, ``int``, ``bool`` or ``str``.
    default : Any
    low, high : float or None
        Allowed closed range (``None`` = unbounded); ``low_open``/``high_open`` make an end open.
    doc : str
        One line: meaning and unit.
    choices : tuple or None
        The allowed values of a ``str`` parameter (the names of a registry).
    """

    name: str
    kind: type
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None

    def allowed(self) -> str:
        """Human-readable allowed set, for error messages and schemas."""
        if self.kind is bool:
            return "true or false"
        if self.choices is not None:
            return f"one of {sorted(self.choices)}"
        lo = "-inf" if self.low is None else repr(self.low)
        hi = "inf" if self.high is None else repr(self.high)
        left = "(" if self.low is None or self.low_open else "["
        right = ")" if self.high is None or self.high_open else "]"
        return f"a{'n integer' if self.kind is int else ' number'} in {left}{lo}, {hi}{right}"

    def check(self, value: Any, owner: str) -> Any:
        """Return ``value`` converted to :attr:`kind`, or raise :class:`ConfigError`."""
        where = f"{owner}.{self.name}" if owner else self.name
        if self.choices is not None:
            if not isinstance(value, str) or value not in self.choices:
                raise ConfigError(f"{where} = {value!r}: allowed are {sorted(self.choices)}")
            return value
        if self.kind is bool:
            if not isinstance(value, bool):
                raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
        if self.kind is int and int(value) != value:
            raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
        value = self.kind(value)
        if not math.isfinite(value):
            raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise ConfigError(f"{where} = {value!r}: allowed is {self.allowed()}")
        return value

    def to_mapping(self) -> dict[str, Any]:
        """Plain-data description (for a scenario schema or a planner)."""
        return {
            "name": self.name,
            "type": self.kind.__name__,
            "default": self.default,
            "low": self.low,
            "high": self.high,
            "low_open": self.low_open,
            "high_open": self.high_open,
            "doc": self.doc,
            "choices": None if self.choices is None else list(self.choices),
        }


class Registered(Protocol):
    """What every registry entry declares: its parameters (and its docstring)."""

    PARAMS: tuple[Param, ...]


Entry = TypeVar("Entry")  #: the entries of one registry


def resolve_params(owner: str, params: tuple[Param, ...], given: Mapping[str, Any] | None) -> dict[str, Any]:
    """Complete ``given`` with defaults and validate every entry against ``params``."""
    given = {} if given is None else given
    if not isinstance(given, Mapping):
        raise ConfigError(f"{owner} = {given!r}: allowed is a mapping of parameter names to values")
    known = {p.name: p for p in params}
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise ConfigError(f"{owner}: unknown parameter {unknown[0]!r}; allowed are {sorted(known)}")
    return {p.name: p.check(given.get(p.name, p.default), owner) for p in params}


def lookup(registry: Mapping[str, Entry], what: str, name: Any) -> Entry:
    """Registry entry for ``name`` or a :class:`ConfigError` listing the allowed names."""
    if not isinstance(name, str) or name not in registry:
        raise ConfigError(f"{what} = {name!r}: allowed are {sorted(registry)}")
    return registry[name]


def describe_registry(registry: Mapping[str, type[Registered]]) -> dict[str, dict[str, Any]]:
    """``{name: {"doc": ..., "params": [...]}}`` for every entry of a registry."""
    return {
        name: {"doc": (cls.__doc__ or "").strip().splitlines()[0], "params": [p.to_mapping() for p in cls.PARAMS]}
        for name, cls in registry.items()
    }
