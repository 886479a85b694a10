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


def _cell(value) -> str:
    return "" if value is None or value == "" else str(value).replace("|", "\\|")


def _fmu_variables(name: str) -> str:
    from fmus.specs import SPECS

    rows = ["| variable | causality | type | unit | start | allowed | meaning |", "|---|---|---|---|---|---|---|"]
    for var in SPECS[name].variables:
        allowed = var.allowed() if var.causality in ("input", "parameter") else ""
        start = "" if var.causality == "output" else var.start
        if var.type == "String" and start is not None and len(str(start)) > 24:
            start = f"({len(str(start))} characters)"
        rows.append(
            f"| `{var.name}` | {var.causality} | {var.type} | {_cell(var.unit)} | {_cell(start)} "
            f"| {_cell(allowed)} | {_cell(var.description)} |"
        )
    return "\n".join(rows)


def _fmu_capabilities() -> str:
    from fmus.interface import CAPABILITY_FLAGS
    from fmus.specs import SPECS

    names = sorted(SPECS)
    rows = ["| flag | " + " | ".join(f"`{n}`" for n in names) + " |", "|---|" + "---|" * len(names)]
    for flag in CAPABILITY_FLAGS:
        values = [str(SPECS[n].capabilities[flag]).lower() for n in names]
        rows.append(f"| {flag} | " + " | ".join(values) + " |")
    return "\n".join(rows)


def _cli_reference() -> str:
    """``cosim --help`` and each subcommand's help, at a fixed width so the text does not depend on
    the terminal it is generated in."""
    import os
    from unittest import mock

    from cosim.cli import build_parser

    with mock.patch.dict(os.environ, {"COLUMNS": "100"}):
        parser = build_parser()
        subparsers = next(a for a in parser._actions if a.choices and a.dest == "command")
        blocks = ["```\n$ cosim --help\n" + parser.format_help().rstrip() + "\n```"]
        for name, sub in subparsers.choices.items():
            blocks.append(f"#### `cosim {name}`\n\n```\n$ cosim {name} --help\n{sub.format_help().rstrip()}\n```")
    return "\n\n".join(blocks)


#: the run whose file the results reference describes: the seed case, short and coarse, implicit
#: (so the strategy's history is recorded) with one snapshot of the gas
LAYOUT_RUN = {
    "end_time": 2.0e-4,
    "fluid.n_particles": 50,
    "coupling.strategy": "implicit",
    "output.snapshot_times": [1.0e-4],
}


def _dimensions(dataset) -> str:
    if dataset.attrs.get("CLASS") == b"DIMENSION_SCALE":
        return dataset.name.rsplit("/", 1)[-1]
    names = []
    for dim in dataset.dims:
        scale = dim[0].name.rsplit("/", 1)[-1] if len(dim) else ""
        names.append(dim.label or scale or "·")
    return " × ".join(names)


def _results_layout() -> str:
    """Every group, dataset (its dimensions and units) and root attribute of a results file,
    read from the file a short run writes."""
    import tempfile

    import h5py

    from cosim.api import simulate

    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "layout.h5"
        simulate(ROOT / "scenarios" / "seed_piston.yaml", LAYOUT_RUN, output=out)
        rows = ["| path | dimensions | units |", "|---|---|---|"]
        with h5py.File(out, "r") as f:
            attributes = sorted(f.attrs)

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset):
                    units = obj.attrs.get("units", "")
                    units = units.decode() if isinstance(units, bytes) else str(units)
                    rows.append(f"| `/{name}` | {_dimensions(obj)} | {units} |")
                elif not len(obj):  # a group that holds only attributes
                    rows.append(f"| `/{name}/` | group (attributes only) | |")

            f.visititems(visit)
    rows.append("")
    rows.append("Root attributes: " + ", ".join(f"`{a}`" for a in attributes) + ".")
    return "\n".join(rows)


#: generated part -> the function writing it
PARTS = {
    "scenario-reference": _scenario_reference,
    "study-reference": _study_reference,
    "cli-reference": _cli_reference,
    "results-layout": _results_layout,
    "fmu-capabilities": _fmu_capabilities,
    **{
        f"fmu-variables.{name}": (lambda name=name: _fmu_variables(name))
        for name in ("fsi_structure", "fsi_fluid", "c_structure", "c_structure3")
    },
}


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
