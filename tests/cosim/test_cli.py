"""The command line: a version, and -q/-v on every subcommand."""

import argparse
import logging

import pytest
from cosim_testing import SEED

import cosim
from cosim.cli import build_parser, main


def subcommands():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_version_names_the_installed_package(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"cosim (fsi-fmi) {cosim.__version__}"


@pytest.mark.parametrize("name", sorted(subcommands()))
def test_every_subcommand_takes_quiet_and_verbose(name):
    parser = subcommands()[name]
    options = {option for action in parser._actions for option in action.option_strings}
    assert {"-q", "--quiet", "-v", "--verbose"} <= options
    positional = [a for a in parser._actions if not a.option_strings and a.nargs is None]
    args = ["x"] * len(positional)
    assert parser.parse_args(args + ["-q"]).verbosity == -1
    assert parser.parse_args(args + ["-vv"]).verbosity == 2
    assert parser.parse_args(args).verbosity == 0
    with pytest.raises(SystemExit):
        parser.parse_args(args + ["-q", "-v"])


def test_verbose_shows_what_the_library_logs_and_quiet_hides_it(project_fmus, tmp_path, capsys):
    short = ["--set", "end_time=1.0e-4", "--set", "output.snapshot_times=[]", "--set", "fluid.n_particles=100"]
    assert main(["run", str(SEED), *short, "-o", str(tmp_path / "v.h5"), "-v"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("complete: finished at t = 0.0001 s")  # the summary is the result either way
    assert "cosim: plan: fluid: " in err and "cosim: plan: structure: " in err
    assert f"cosim: results: {tmp_path / 'v.h5'}" in err
    assert main(["run", str(SEED), *short, "-o", str(tmp_path / "q.h5"), "-q"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("complete: ") and err == ""
    assert logging.getLogger("cosim").level == logging.ERROR
