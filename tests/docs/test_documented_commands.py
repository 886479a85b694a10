"""Every ``$ cosim ...`` block of the README, the explanation and the scenario reference prints what
it shows.

A block is a fenced block whose first line is ``$ cosim ARGS`` (continued by a trailing ``\\``), and
the lines after it are what the command prints; ``...`` elides lines, or the rest of a line. The
command runs through the CLI in a scratch folder holding the checkout's scenarios (output paths
under ``/tmp/`` are moved into it), and each shown run of lines must appear, in order, with
whitespace and line breaks free (the docs wrap long messages). What differs between machines is
masked on both sides: measured times and the plan's cost estimate, and the checkout's path.
The how-to guides and the tutorial have their own tests (``test_howtos.py``).
"""

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [
    ROOT / "README.md",
    ROOT / "docs" / "reference" / "scenario.md",
    *sorted((ROOT / "docs" / "explanation").glob("*.md")),
]
BLOCK = re.compile(r"^```(?:output)?\n\$ cosim ((?:[^\n]*\\\n)*[^\n]*)\n(.*?)^```", re.M | re.S)

#: what a machine's speed changes: a time with its share, the total of the components, the wall
#: time, the plan's estimate of the cost and the probes it made
MACHINE = [
    (re.compile(r"\d+(?:\.\d+)? s \(\d+%\)"), "<time>"),
    (re.compile(r"all components \d+(?:\.\d+)? s"), "all components <time>"),
    (re.compile(r"wall time +\d+(?:\.\d+)? s"), "wall time <time>"),
    (re.compile(r"cost estimate .*?(?=\n  \S|\Z)", re.S), "cost estimate <estimate>"),
    (
        re.compile(r"fluid steps +~\d+ CFL sub-steps \([\d.]+ per coupling step;"),
        "fluid steps ~<n> CFL sub-steps (<n> per coupling step;",
    ),
    (re.compile(r"(?:^|(?<=\n))\s+probes in-process.*"), ""),
]


def documented_commands() -> list:
    found = []
    for path in DOCUMENTS:
        for args, printed in BLOCK.findall(path.read_text()):
            if "--help" not in args:  # the CLI reference's help texts are generated and tested as such
                found.append(pytest.param(args.replace("\\\n", " "), printed, id=f"{path.name}: cosim {args[:60]}"))
    return found


def comparable(text: str) -> str:
    text = text.replace(str(ROOT), "<checkout>").replace("/work/main", "<checkout>")
    for pattern, mask in MACHINE:
        text = pattern.sub(mask, text)
    return " ".join(text.split())


@pytest.mark.slow
@pytest.mark.parametrize("args, printed", documented_commands())
def test_the_command_prints_what_the_document_shows(args, printed, tmp_path, monkeypatch, capsys):
    from cosim.cli import main

    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    monkeypatch.chdir(tmp_path)
    try:
        main(shlex.split(args.replace("/tmp/", f"{tmp_path}/")))
    except SystemExit:  # a refused run, or argparse's usage errors
        pass
    out, err = capsys.readouterr()
    got = comparable(out + err)
    position = 0
    for shown in re.split(r"(?:^|\s)\.\.\.(?=\s|$)", printed, flags=re.M):
        wanted = comparable(shown)
        if not wanted:
            continue
        found = got.find(wanted, position)
        assert found >= 0, (
            f"`cosim {args}` no longer prints (after what matched before it):\n{wanted}\n\nit prints:\n{out + err}"
        )
        position = found + len(wanted)
