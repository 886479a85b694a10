"""Each hostile scenario input named in the reliability requirements: what is refused (a
ScenarioError naming the key, the value and what is allowed), what is accepted as YAML users mean
it, and nothing that hangs or raises anything else."""

import signal
import time

import pytest
from cosim_testing import ROOT

from cosim.errors import ScenarioError
from cosim.scenario import load_scenario, parse_yaml, resolve_data
from cosim.scenario.loader import MAX_DOCUMENT_BYTES, MAX_NESTING, MAX_VALUES, read_scenario_file
from cosim.scenario.rules import MAX_COUPLING_STEPS

SEED = ROOT / "scenarios" / "seed_piston.yaml"
C_SCENARIO = ROOT / "scenarios" / "seed_piston_c_structure.yaml"


@pytest.fixture(autouse=True)
def _no_hang():
    """Every case here is answered within seconds (a hang fails the test instead of the suite)."""

    def hang(signum, frame):
        raise TimeoutError("no answer within 30 s")

    previous = signal.signal(signal.SIGALRM, hang)
    signal.alarm(30)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def problems(*overrides, path=SEED):
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, list(overrides))
    return info.value.problems


def text_problems(text):
    with pytest.raises(ScenarioError) as info:
        parse_yaml(text)
    return info.value.problems


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "[1, 2]", "{a: 1}", "2001-12-14", '"a\\0b"'])
def test_a_structure_parameter_must_be_a_finite_scalar(value):
    lines = problems(f"structure.parameters.mass={value}")
    assert len(lines) == 1 and lines[0].startswith("structure.parameters.mass: ")
    assert "allowed: a finite number, an integer, true or false, or a string" in lines[0]


def test_a_null_parameter_is_not_set():
    scenario = load_scenario(SEED, ["structure.parameters.mass=null"])
    assert "mass" not in scenario.structure.parameters
    assert scenario.digest == resolve_data(scenario.mapping()).digest


def test_two_roles_on_one_variable_name_both_keys():
    lines = problems("structure.variables.force=s", path=C_SCENARIO)
    assert lines == [
        "structure.variables.force: 's' is also the variable of structure.variables.displacement; "
        "allowed: a different variable for each role",
        "structure.variables.displacement: 's' is also the variable of structure.variables.force; "
        "allowed: a different variable for each role",
    ]


def test_set_by_key_on_a_list_names_the_list():
    assert problems("fluid.regions.rho=2") == [
        "--set fluid.regions.rho: fluid.regions is a list; allowed: one of its items, e.g. fluid.regions[0].rho"
    ]
    assert problems("fluid[0]=2") == ["--set fluid[0]: fluid is not a list; allowed: a key name after fluid"]


@pytest.mark.parametrize(
    "sets, key",
    [
        (("start_time=-1.7e308", "end_time=1.7e308"), "end_time"),
        (("end_time=1.7e308",), "coupling.step"),
        (("coupling.step=1e-300",), "coupling.step"),
        (
            ("start_time=1e20", "end_time=1.0000000000001e20", "coupling.step=1e-5", "output.snapshot_times=[]"),
            "coupling.step",
        ),
    ],
)
def test_run_spans_and_steps_that_cannot_be_meant(sets, key):
    lines = problems(*sets)
    assert len(lines) == 1 and lines[0].startswith(f"{key}: ")


def test_the_step_limit_is_a_billion():
    assert MAX_COUPLING_STEPS == 10**9
    lines = problems("end_time=20000", "output.snapshot_times=[]")
    assert "makes 2e+09 coupling steps" in lines[0] and "allowed: at most 1e+09 steps" in lines[0]


@pytest.mark.parametrize("key", ["fluid.n_particles", "end_time", "structure.parameters.mass", "piston.area"])
def test_a_400_digit_integer_is_refused_as_too_large(key):
    lines = problems(f"{key}={'9' * 400}")
    assert lines == [
        f"{key}: an integer of 400 digits is too large (at most 9007199254740992 in "
        f"magnitude); allowed: " + lines[0].split("allowed: ", 1)[1]
    ]


def test_a_5000_digit_integer_in_yaml_is_a_scenario_error():
    assert text_problems("n: " + "9" * 5000)[0].startswith("not valid YAML: ")


def test_integral_floats_are_counts_and_fractions_are_not():
    scenario = load_scenario(SEED, ["fluid.n_particles=1e3"])
    assert scenario.fluid.n_particles == 1000 and type(scenario.fluid.n_particles) is int
    assert scenario.digest == load_scenario(SEED, ["fluid.n_particles=1000"]).digest
    assert problems("fluid.n_particles=150.5") == [
        "fluid.n_particles: 150.5 is not a whole number; allowed: an integer >= 2"
    ]


def test_a_merge_key_is_taken_and_its_keys_overridden(tmp_path):
    text = SEED.read_text().replace(
        "    - {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}     # next to the piston\n"
        "    - {x_start: 0.5, x_end: 1.0, rho: 10.0, u: 0.0, p: 1.0e6}    # beyond the membrane\n",
        "    - &left {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}\n"
        "    - <<: *left\n      x_start: 0.5\n      x_end: 1.0\n      rho: 10.0\n      p: 1.0e6\n",
    )
    assert "<<: *left" in text
    (tmp_path / "merge.yaml").write_text(text)
    merged = load_scenario(tmp_path / "merge.yaml")
    assert merged.fluid.regions == load_scenario(SEED).fluid.regions
    assert text_problems("a: &b {x: 1}\nc:\n  <<: *b\n  y: 1\n  y: 2\n") == [
        "y: duplicate key (lines 4 and 5); the later value would silently win"
    ]


def test_a_latin1_file_names_the_line_and_byte(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"name: seed\ndescription: caf\xe9\n")
    with pytest.raises(ScenarioError) as info:
        read_scenario_file(path)
    assert info.value.problems == [
        "line 2: the byte b'\\xe9' is not UTF-8 (a Latin-1 file?); allowed: UTF-8 text (save the file as UTF-8)"
    ]


@pytest.mark.parametrize(
    "text, start",
    [
        ("name: a\x01b\n", "not valid YAML: unacceptable character #x0001"),
        ('name: "a\\0b"\n', "name: 'a\\x00b' contains the control character U+0000"),
        ('name: "\\ud800"\n', "name: '\\ud800' is not valid Unicode text"),
    ],
)
def test_control_characters_and_surrogates_are_refused(text, start):
    with pytest.raises(ScenarioError) as info:
        resolve_data(dict(load_scenario(SEED).mapping(), **parse_yaml(text)))
    assert info.value.problems[0].startswith(start)


def test_a_complex_key_is_refused():
    assert text_problems("? [a, b]\n: 1\n") == ["line 1: a key that is a list; allowed: a name"]


def test_deep_nesting_is_refused_in_text_and_in_data():
    assert (
        text_problems("a: " + "[" * 5000 + "]" * 5000)[0] == f"line 1: nested {MAX_NESTING + 1} levels deep; "
        f"allowed: at most {MAX_NESTING}"
    )
    deep = {}
    node = deep
    for _ in range(5000):
        node["a"] = {}
        node = node["a"]
    with pytest.raises(ScenarioError, match="nested more than 32 levels deep"):
        resolve_data(deep)


def test_alias_bombs_and_recursive_aliases_are_refused_at_once():
    bomb = "".join(
        f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n" if i else "l0: &l0 [x, x, x, x, x]\n" for i in range(9)
    )
    shared = ["x"] * 10
    for _ in range(8):
        shared = [shared] * 10  # 1e9 values once expanded, 90 objects in memory
    tic = time.perf_counter()
    assert text_problems(bomb)[0].startswith(f"<top level>: more than {MAX_VALUES} values once its aliases")
    with pytest.raises(ScenarioError, match="an alias bomb"):
        resolve_data(dict(load_scenario(SEED).mapping(), description=shared))
    assert "recursive" in text_problems("a: &a [*a]\n")[0]
    assert time.perf_counter() - tic < 5


def test_a_document_over_the_size_limit_is_refused(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text("description: " + "x" * MAX_DOCUMENT_BYTES + "\n")
    with pytest.raises(ScenarioError, match="a file of more than 1000000 bytes"):
        load_scenario(path)


def test_yaml_tags_that_build_objects_are_refused():
    assert "could not determine a constructor" in text_problems("a: !!python/object:os.system ls\n")[0]
    assert text_problems("a: !!timestamp 2001-02-30\n")[0].startswith("not valid YAML: ")
    assert problems("name=!!binary aGVsbG8=") == ["name: b'hello' is bytes, expected a string"]


def test_a_region_narrower_than_a_particle_spacing_is_refused_without_a_hang():
    edge = "0.999999999999"
    lines = problems(f"fluid.regions[0].x_end={edge}", f"fluid.regions[1].x_start={edge}")
    assert len(lines) == 1 and lines[0].startswith("fluid.regions[1]: 9.99")
    assert (
        "narrower than one particle spacing" in lines[0]
        and "allowed: a region at least one particle spacing wide, or n_particles >= 1e+11" in lines[0]
    )


@pytest.mark.parametrize(
    "sets, start, words",
    [
        (
            ("fluid.regions[0].p=1e308",),
            "fluid.regions[0]: ",
            "specific internal energy p / ((gamma - 1) rho) overflow",
        ),
        (("fluid.regions[0].u=1e200",), "fluid.regions[0]: ", "energy per volume"),
        (("fluid.regions[0].p=1e200",), "coupling.step: ", "more than fluid.max_substeps = 10000000"),
        (("fluid.tube.x_left=-1.7e308", "fluid.tube.x_right=1.7e308"), "fluid.tube.x_right: ", "not a finite number"),
        (("piston.area=1e300", "piston.ambient_pressure=1e300"), "piston.area: ", "the ambient force is not a finite"),
        (
            (
                "fluid.tube.x_right=1e-12",
                "fluid.regions[0].x_end=0.5e-12",
                "fluid.regions[1].x_start=0.5e-12",
                "fluid.regions[1].x_end=1e-12",
            ),
            "coupling.step: ",
            "CFL sub-steps of the fluid per coupling step",
        ),
    ],
)
def test_states_whose_figures_overflow_are_refused(sets, start, words):
    lines = problems(*sets)
    assert len(lines) >= 1 and lines[0].startswith(start) and words in lines[0], lines
