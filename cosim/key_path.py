"""Key paths: how ``--set``, study axes and problem messages name one value of a scenario.

A path is keys joined by dots, each followed by any number of list indices::

    coupling.step                       fluid.regions[1].rho
    structure.parameters."mass1.m"      structure.parameters."body.r_0[1]"

A key is written bare when it holds none of ``. " [ ] =`` (a bare key of digits only is a list
index: ``regions.1`` is ``regions[1]``), or in double quotes, inside which everything is the
key's own text except two escapes, ``\\"`` (a quote) and ``\\\\`` (a backslash). Quoting is how a
variable name of another tool's FMU is reached whole: Modelica names hold dots (``mass1.m``),
brackets (``x[1]``) and parentheses (``der(x)``). In ``KEY.PATH=VALUE`` the value starts after the
first ``=`` outside quotes. :func:`format_path` writes a path back so that :func:`parse_path`
reads the same keys: messages name a dotted key in quotes.
"""

from __future__ import annotations

import re
from typing import Iterable

_BARE = re.compile(r'[^."\[\]=]+')
_INDEX = re.compile(r"\[(\d+)\]")
_EXAMPLES = 'e.g. coupling.step, fluid.regions[1].rho, structure.parameters."mass1.m"'


class KeyPathError(ValueError):
    """A key path that cannot be read; the message says where and what is allowed."""


def parse_assignment(text: str) -> tuple[list[str | int], str]:
    """``'KEY.PATH=VALUE'`` -> (the path's keys and indices, the VALUE text)."""
    parts, end = _parse(text, stop="=")
    if end == len(text):
        raise KeyPathError(
            "expected KEY.PATH=VALUE, e.g. coupling.step=1e-5 or "
            'structure.parameters."mass1.m"=0.5 (a key with dots in double quotes)'
        )
    return parts, text[end + 1 :]


def parse_path(text: str) -> list[str | int]:
    """``'a.b[0]."c.d"'`` -> ``['a', 'b', 0, 'c.d']``."""
    return _parse(text, stop="")[0]


def quote_key(key: object) -> str:
    """``key`` as a path writes it: bare when it can be, else in double quotes."""
    key = str(key)
    if _BARE.fullmatch(key) and key == key.strip() and not (key.isascii() and key.isdigit()):
        return key
    return '"' + key.replace("\\", "\\\\").replace('"', '\\"') + '"'


def format_path(parts: Iterable[str | int]) -> str:
    """The text of a path of keys and indices (:func:`parse_path` reads it back)."""
    out = ""
    for part in parts:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + quote_key(part)
    return out


def _parse(text: str, stop: str) -> tuple[list[str | int], int]:
    """The keys and indices of the path at the start of ``text``, and where it ends (at the first
    unquoted character of ``stop``, or the end of ``text``; spaces around the path are dropped)."""
    parts: list[str | int] = []
    i, n = _skip_spaces(text, 0), len(text)
    while True:
        if i < n and text[i] == '"':
            key, i = _quoted(text, i)
            parts.append(key)
        else:
            match = _BARE.match(text, i)
            if match is None:
                raise KeyPathError(
                    _where(
                        text,
                        i,
                        "a key is missing (two dots, a leading or a trailing dot?)"
                        if i == n or text[i] in ".="
                        else f"{text[i]!r} cannot start a key",
                    )
                )
            key = match.group()
            i = match.end()
            if _ends(text, _skip_spaces(text, i), stop):
                key = key.rstrip()
            parts.append(int(key) if key.isascii() and key.isdigit() else key)
        while i < n and text[i] == "[":
            match = _INDEX.match(text, i)
            if match is None:
                raise KeyPathError(_where(text, i, "a list index is a whole number in brackets, e.g. [0]"))
            parts.append(int(match.group(1)))
            i = match.end()
        if _ends(text, _skip_spaces(text, i), stop):
            return parts, _skip_spaces(text, i)
        if text[i] == '"':
            raise KeyPathError(
                _where(text, i, 'a quote inside a key; allowed: the whole key in quotes, between dots: a."b.c"')
            )
        if text[i] != ".":
            raise KeyPathError(
                _where(text, i, f"{text[i]!r} after a key; allowed: '.', '[index]'" + (f" or {stop!r}" if stop else ""))
            )
        i += 1


def _ends(text: str, i: int, stop: str) -> bool:
    return i == len(text) or (bool(stop) and text[i] in stop)


def _quoted(text: str, start: int) -> tuple[str, int]:
    """The key of the double-quoted key at ``text[start]``, and the index after its closing quote."""
    out, i, n = [], start + 1, len(text)
    while i < n:
        char = text[i]
        if char == "\\" and i + 1 < n and text[i + 1] in '"\\':
            out.append(text[i + 1])
            i += 2
        elif char == '"':
            if i == start + 1:
                raise KeyPathError(_where(text, start, 'an empty key ""'))
            return "".join(out), i + 1
        else:
            out.append(char)
            i += 1
    raise KeyPathError(
        _where(text, start, 'a quoted key is not closed; allowed: a closing " (write a quote inside a key as \\")')
    )


def _skip_spaces(text: str, i: int) -> int:
    while i < len(text) and text[i] == " ":
        i += 1
    return i


def _where(text: str, i: int, what: str) -> str:
    return f"{what} at character {i + 1} of {text!r}; {_EXAMPLES}"
