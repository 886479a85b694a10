"""Key paths: dotted and quoted keys in --set, study axes and problem messages."""

import pytest
from cosim_testing import SEED

from cosim.cli import main
from cosim.errors import ScenarioError
from cosim.key_path import KeyPathError, format_path, parse_assignment, parse_path
from cosim.scenario import load_scenario, parse_override


@pytest.mark.parametrize(
    "text, parts, value",
    [
        ("coupling.step=1e-5", ["coupling", "step"], "1e-5"),
        ("fluid.regions[1].rho=8", ["fluid", "regions", 1, "rho"], "8"),
        ("fluid.regions.1.rho=8", ["fluid", "regions", 1, "rho"], "8"),  # a bare key of digits is an index
        ('structure.parameters."mass1.m"=0.5', ["structure", "parameters", "mass1.m"], "0.5"),
        ('structure.parameters."body.r_0[1]"=2', ["structure", "parameters", "body.r_0[1]"], "2"),
        ("structure.parameters.der(x)=0", ["structure", "parameters", "der(x)"], "0"),  # parentheses are plain
        ('a."x=y"=2', ["a", "x=y"], "2"),  # '=' inside quotes is the key's
        ('a."say \\"hi\\""=1', ["a", 'say "hi"'], "1"),
        ('a."back\\\\slash"=1', ["a", "back\\slash"], "1"),
        ('a."1"=2', ["a", "1"], "2"),  # quoted digits stay a key
        ("  coupling.step = 2e-5", ["coupling", "step"], " 2e-5"),  # spaces around the key dropped
        ("output.file=a=b.h5", ["output", "file"], "a=b.h5"),  # the value may hold '='
    ],
)
def test_a_path_reads_its_keys_and_indices(text, parts, value):
    assert parse_assignment(text) == (parts, value)


@pytest.mark.parametrize(
    "parts",
    [
        ["structure", "parameters", "mass1.m"],
        ["fluid", "regions", 1, "rho"],
        ["a", "1"],
        ["a", 'q"z\\'],
        ["a", " padded "],
        ["a", "x=y"],
        ["a", "b[0]"],
        ["a", "b", 0, 2, "c"],
    ],
)
def test_format_path_writes_what_parse_path_reads(parts):
    assert parse_path(format_path(parts)) == parts


def test_format_path_quotes_only_what_needs_it():
    assert format_path(["structure", "parameters", "mass1.m"]) == 'structure.parameters."mass1.m"'
    assert format_path(["fluid", "regions", 1, "rho"]) == "fluid.regions[1].rho"


@pytest.mark.parametrize(
    "text, message",
    [
        ("a..b=1", "a key is missing (two dots, a leading or a trailing dot?) at character 3 of 'a..b=1'"),
        (".a=1", "a key is missing (two dots, a leading or a trailing dot?) at character 1"),
        ("a.=1", "a key is missing (two dots, a leading or a trailing dot?) at character 3"),
        ("=1", "a key is missing (two dots, a leading or a trailing dot?) at character 1"),
        (
            'a."b=1',
            'a quoted key is not closed; allowed: a closing " (write a quote inside a key as \\") at character 3',
        ),
        ('a.""=1', 'an empty key "" at character 3'),
        ('a.b"c"=1', 'a quote inside a key; allowed: the whole key in quotes, between dots: a."b.c" at character 4'),
        ('a."b"c=1', "'c' after a key; allowed: '.', '[index]' or '=' at character 6"),
        ("a.b[x]=1", "a list index is a whole number in brackets, e.g. [0] at character 4"),
        ("a.b[1=1", "a list index is a whole number in brackets, e.g. [0] at character 4"),
        ("[0]=1", "'[' cannot start a key at character 1"),
        ("a.b]=1", "']' after a key; allowed: '.', '[index]' or '=' at character 4"),
        ("coupling.step", "expected KEY.PATH=VALUE, e.g. coupling.step=1e-5"),
    ],
)
def test_a_malformed_path_says_where_and_what_is_allowed(text, message):
    with pytest.raises(KeyPathError) as info:
        parse_assignment(text)
    assert message in str(info.value)
    with pytest.raises(ScenarioError) as info:
        parse_override(text)
    (problem,) = info.value.problems
    assert problem.startswith(f"--set {text!r}: ") and message in problem


def test_set_reaches_a_dotted_key_and_messages_quote_it():
    scenario = load_scenario(
        SEED,
        [
            "structure.fmu=other.fmu",
            "structure.variables={force: force.f, displacement: mass1.s, velocity: mass1.v, acceleration: null}",
            "structure.parameters={}",
            'structure.parameters."mass1.m"=0.5',
            "structure.parameters.mass1=7",
        ],
    )
    assert scenario.structure.parameters == {"mass1.m": 0.5, "mass1": 7}
    assert scenario.structure.variables["displacement"] == "mass1.s"
    with pytest.raises(ScenarioError) as info:
        load_scenario(SEED, ['coupling.guard."max.pressure"=1'])
    assert any(p.startswith('coupling.guard."max.pressure": unknown key') for p in info.value.problems), (
        info.value.problems
    )


def test_the_cli_refuses_a_malformed_path_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "never.h5"
    assert main(["run", str(SEED), "--set", 'structure.parameters."mass1.m=0.5', "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "a quoted key is not closed" in err and not out.exists()
