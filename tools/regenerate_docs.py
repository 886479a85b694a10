"""Rewrite the generated parts of the docs from the code (or, with ``--check``, report the stale ones).

A generated part stands between ``<!-- generated: NAME -->`` and ``<!-- end generated -->``; NAME
is a key of :data:`PARTS`, the function that writes it. ``tests/cosim/test_docs_reference.py``
fails while any part differs from what its function writes today.

    .venv/bin/python tools/regenerate_docs.py            # rewrite every generated part
    .venv/bin/python tools/regenerate_docs.py --check    # exit 1 and name the stale parts
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
BLOCK = re.compile(r"(<!-- generated: (?P<name>[\w.-]+) -->\n)(?P<body>.*?)(<!-- end generated -->)", re.S)


def _scenario_reference() -> str:
    from cosim.scenario import reference_table
    return reference_table()


def _study_reference() -> str:
    from cosim.study.schema import reference_table
    return reference_table()


#: generated part -> the function writing it
PARTS = {"scenario-reference": _scenario_reference, "study-reference": _study_reference}


def generated_parts(text: str):
    """``(name, body)`` of every generated part of a document."""
    return [(m.group("name"), m.group("body")) for m in BLOCK.finditer(text)]


def regenerate(text: str) -> str:
    """``text`` with every generated part written anew."""
    return BLOCK.sub(lambda m: f"{m.group(1)}{PARTS[m.group('name')]()}\n{m.group(4)}", text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 when a part is stale")
    args = parser.parse_args(argv)
    stale = []
    for path in sorted(DOCS.rglob("*.md")):
        text = path.read_text()
        new = regenerate(text)
        if new != text:
            stale.append(path.relative_to(ROOT))
            if not args.check:
                path.write_text(new)
    verb = "stale" if args.check else "rewritten"
    for path in stale:
        print(f"{verb}: {path}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
