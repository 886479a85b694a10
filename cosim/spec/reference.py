"""A schema's reference: every key, its default, what it allows and its meaning, as markdown."""

from __future__ import annotations

from typing import Iterator, Mapping

from .nodes import ABSENT, REQUIRED, Any_, ListOf, MapOf, Node, ParameterValue, Scalar, Section, Toggle, join_path


def walk_docs(node: Node, path: str = "", when: str = "") -> Iterator[tuple[str, Node, str]]:
    """Yield ``(key_path, node, when)`` for every documented key, depth first (for the reference).

    ``when`` is empty for a key every value of its section takes, else the condition under which
    it is taken (``"strategy: implicit, parallel"``): a variant's keys are listed once, after the
    section's own keys, with the values of the chooser that take them.
    """
    if isinstance(node, Toggle):
        node = node.section
    if isinstance(node, Section):
        for key, sub in node.fields.items():
            p = join_path(path, key)
            yield p, sub, when
            yield from walk_docs(sub, p, when)
        for key, sub, values in _variant_keys(node):
            assert node.chooser is not None, "a section with variants names the key choosing them"
            p = join_path(path, key)
            condition = f"{join_path(path, node.chooser)}: {', '.join(values)}"
            condition = f"{when}; {condition}" if when else condition
            yield p, sub, condition
            yield from walk_docs(sub, p, condition)
    elif isinstance(node, ListOf):
        yield from walk_docs(node.item, path + "[i]", when)
    elif isinstance(node, MapOf):
        yield from walk_docs(node.value, path + ".<name>", when)


def _variant_keys(section: Section) -> list[tuple[str, Node, list[str]]]:
    """``[(key, node, [chooser values taking it])]`` over a section's variants: a key the variants
    share with one schema is one row, a key with different schemas one row per schema."""
    rows: list[tuple[str, Node, list[str]]] = []
    for value, extra in section.variants.items():
        for key, sub in extra.items():
            row = next((r for r in rows if r[0] == key and r[1] == sub), None)
            if row is None:
                rows.append((key, sub, [str(value)]))
            else:
                row[2].append(str(value))
    return rows


#: what the reference says a node that is not a :class:`Scalar` takes (by class name)
KIND_WORDS = {
    "Section": "a mapping of the keys below",
    "ListOf": "a list of mappings (keys below)",
    "MapOf": "a mapping of names to values",
    "Toggle": "on: true or a mapping of its parameters; off: false, null or left out",
    "Any_": "any value",
    "ParameterValue": ParameterValue.ALLOWED + " (null: not set)",
}


def _allowed(node: Node, words: Mapping[str, str]) -> str:
    if isinstance(node, Scalar):
        return node.allowed()
    if isinstance(node, ListOf) and isinstance(node.item, Scalar):
        return f"a list, each {node.item.allowed()}" + (" (or one value)" if node.scalar_ok else "")
    if isinstance(node, ListOf) and isinstance(node.item, Any_):
        return "a list of values"
    return words.get(type(node).__name__, "a value")


def reference_table(schema: Node, kind_words: Mapping[str, str] | None = None) -> str:
    """A schema's reference as a markdown table: every key, its default, what it allows, its meaning.

    ``kind_words`` adds (or replaces) the descriptions of node classes beside :data:`KIND_WORDS`.
    """
    words = dict(KIND_WORDS, **(kind_words or {}))
    lines = ["| key | default | allowed | meaning |", "|---|---|---|---|"]
    for path, node, when in walk_docs(schema):
        default = getattr(node, "default", "")
        default = "required" if default is REQUIRED else ("—" if default is ABSENT else repr(default))
        allowed = _allowed(node, words)
        node_unit = getattr(node, "unit", "")
        unit = f" [{node_unit}]" if node_unit else ""
        only = f" (only with {when})" if when else ""
        lines.append(f"| `{path}` | {default} | {allowed} | {node.doc}{unit}{only} |")
    return "\n".join(lines)
