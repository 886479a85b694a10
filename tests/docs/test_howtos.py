"""The tutorial and the how-to guides show what the code does today.

- The examples of ``docs/howto/add_effect.md`` and ``add_strategy.md`` run as written and print
  what the guides say they print. Each guide's ``python`` blocks are run, in order, as one script
  in a fresh interpreter from the checkout: the examples register an effect or a strategy, and a
  registry entry made here would leak into the other tests (and the scenario schema is built from
  the registries when ``cosim.scenario`` is first imported). The guide's ``output`` block after
  its last ``python`` block is what the script must print.
- The tutorial's scenario is the seed changed as its diff shows, and each mistake of its last
  section gets the message it shows, through the CLI.
- The study file of ``docs/howto/study.md`` lists the runs it shows, and the variant it shows
  refused is refused with its message.
"""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HOWTO = ROOT / "docs" / "howto"


def blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", text, re.S | re.M)


def example_and_output(name: str) -> tuple[str, str]:
    """The guide's ``python`` blocks as one script, and the ``output`` block after the last one."""
    text = (HOWTO / name).read_text()
    code = blocks(text, "python")
    assert code, f"{name} has no python example"
    after_code = text[text.rindex("```python") :]
    printed = blocks(after_code, "output")[0]
    return "\n".join(code), printed


def run_example(name: str, tmp_path: Path) -> str:
    script, printed = example_and_output(name)
    path = tmp_path / (Path(name).stem + "_example.py")
    path.write_text(script)
    done = subprocess.run([sys.executable, str(path)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"docs/howto/{name} example failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout, printed


@pytest.fixture(scope="module")
def project_fmus():
    """The project's FMUs, built here once rather than by the example (which builds on first use)."""
    from fmus.build import ensure_fmu

    return [ensure_fmu(name) for name in ("fsi_fluid", "fsi_structure")]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["add_effect.md", "add_strategy.md"])
def test_the_examples_run_as_written_and_print_what_the_guide_shows(name, project_fmus, tmp_path):
    stdout, printed = run_example(name, tmp_path)
    assert stdout == printed, f"docs/howto/{name}: the example now prints\n{stdout}"


# -- the tutorial's mistakes and the study how-to's file, through the CLI -------------------------------------

TUTORIAL = ROOT / "docs" / "tutorial.md"
#: a documented command and what it prints: ```output, "$ cosim ARGS", then the lines it prints
COMMAND = re.compile(r"^```output\n\$ cosim (.*?)\n(.*?)^```", re.S | re.M)


def apply_diff(text: str, diff: str) -> str:
    """``text`` changed as the normal-format ``diff`` output shows (its ``<`` lines become its ``>`` lines)."""
    for hunk in re.split(r"^\d+(?:,\d+)?c\d+(?:,\d+)?\n", diff, flags=re.M)[1:]:
        old, new = hunk.split("---\n")
        old = "".join(line[2:] + "\n" for line in old.splitlines())
        new = "".join(line[2:] + "\n" for line in new.splitlines())
        assert text.count(old) == 1, f"the tutorial's diff does not apply: {old!r}"
        text = text.replace(old, new)
    return text


def without_effects(text: str) -> str:
    """The scenario with its ``fluid.effects`` section deleted."""
    kept, section, inside = [], None, False
    for line in text.splitlines(keepends=True):
        if line[:1].isalpha():
            section = line.split(":")[0]
        inside = section == "fluid" and (line.startswith("  effects:") or (inside and line.startswith("    ")))
        if not inside:
            kept.append(line)
    return "".join(kept)


@pytest.fixture
def tutorial_folder(tmp_path, monkeypatch):
    """A working folder as the tutorial leaves it: the checkout's scenarios, ``my_piston.yaml`` made
    from the seed by the tutorial's diff, the two broken scenarios it describes, and a results file
    of the seed already there."""
    text = TUTORIAL.read_text()
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    diff = blocks(text[text.index("diff scenarios/seed_piston.yaml my_piston.yaml") :], "output")[0]
    mine = apply_diff((ROOT / "scenarios" / "seed_piston.yaml").read_text(), diff)
    (tmp_path / "my_piston.yaml").write_text(mine)
    (tmp_path / "no_effects.yaml").write_text(without_effects(mine))
    (tmp_path / "broken.yaml").write_text(blocks(text, "yaml")[0])
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "seed_piston.h5").write_bytes(b"an earlier run")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def cli_output(args: str, capsys) -> str:
    from cosim.cli import main

    try:
        main(shlex.split(args))
    except SystemExit:  # argparse's usage errors
        pass
    out, err = capsys.readouterr()
    return out + err


MISTAKES = COMMAND.findall(TUTORIAL.read_text().split("## 3. Mistakes")[1])


def test_the_tutorials_scenario_is_the_seed_changed_as_its_diff_shows(tutorial_folder):
    from cosim.scenario import load_scenario

    mine = load_scenario(tutorial_folder / "my_piston.yaml")
    assert (mine.fluid.gamma, mine.fluid.n_particles, mine.coupling.strategy) == (1.6667, 300, "implicit")


@pytest.mark.parametrize("args, printed", MISTAKES, ids=[args for args, _ in MISTAKES])
def test_each_mistake_of_the_tutorial_gets_the_message_it_shows(args, printed, project_fmus, tutorial_folder, capsys):
    assert cli_output(args, capsys) == printed


def test_the_study_file_of_the_howto_lists_its_runs_and_refuses_steps_that_do_not_divide(tmp_path, monkeypatch, capsys):
    text = (HOWTO / "study.md").read_text()
    study = blocks(text, "yaml")[0]
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    (tmp_path / "studies").mkdir()
    monkeypatch.chdir(tmp_path)
    documented = dict(COMMAND.findall(text))
    (tmp_path / "studies" / "my_first_study.yaml").write_text(study)
    listed = cli_output("study studies/my_first_study.yaml --list", capsys)
    key = re.compile(r"^  [0-9a-f]{12}  ", re.M)  # a run's cache key: the FMUs' sources are part of it
    assert key.sub("  KEY  ", listed) == key.sub("  KEY  ", documented["study studies/my_first_study.yaml --list"])
    wrong = study.replace("values: [2.0e-4, 1.0e-4, 5.0e-5, 2.5e-5]", "values: [1.6e-4, 8.0e-5, 4.0e-5, 2.0e-5]")
    (tmp_path / "studies" / "my_first_study.yaml").write_text(wrong)
    refused = cli_output("study studies/my_first_study.yaml", capsys)
    assert refused == next(
        printed
        for args, printed in COMMAND.findall(text)
        if args == "study studies/my_first_study.yaml" and "problems" in printed
    )


# -- the effect guide's commands, with its effect registered ---------------------------------------------------

#: a measured time and its share, in a summary's cost lines: it differs between runs
TIMING = re.compile(r"\d+\.\d+ s \(\d+%\)")

CLI_WITH_EFFECT = """
import contextlib, io, shlex, sys
import fluid
{step_one}
fluid.EFFECTS["uniform_heating"] = UniformHeating  # before cosim.scenario is imported
from cosim.cli import main
for args in {commands!r}:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        try:
            main(shlex.split(args))
        except SystemExit:
            pass
    print(out.getvalue(), end="")
    print("<<end of command>>")
"""


def shown_lines(printed: str, command: str) -> list[str]:
    """What a guide's block shows of a command's output: its lines but the elisions (``...``),
    filtered as the command's ``| grep PATTERN`` does, timings masked."""
    pattern = command.split("| grep ", 1)[1].strip() if "| grep " in command else ""
    return [TIMING.sub("<time>", line) for line in printed.splitlines() if line.strip() != "..." and pattern in line]


@pytest.mark.slow
def test_the_effect_guides_commands_print_what_it_shows_once_the_effect_is_registered(project_fmus, tmp_path):
    text = (HOWTO / "add_effect.md").read_text()
    step_one = blocks(text, "python")[0]
    shown = [(args.split(" | ")[0], args, printed) for args, printed in COMMAND.findall(text)]
    script = tmp_path / "cli_with_effect.py"
    script.write_text(CLI_WITH_EFFECT.format(step_one=step_one, commands=[cli for cli, _, _ in shown]))
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    outputs = done.stdout.split("<<end of command>>\n")[:-1]
    assert len(outputs) == len(shown)
    for (_, args, printed), output in zip(shown, outputs):
        wanted = shown_lines(printed, args)
        got = iter(TIMING.sub("<time>", line) for line in output.splitlines())
        missing = [line for line in wanted if not any(line == candidate for candidate in got)]
        assert not missing, f"add_effect.md, `cosim {args}`: not printed (in this order): {missing}\n{output}"


def test_the_tolerance_study_of_the_howto_unions_its_families(tmp_path, monkeypatch):
    from cosim.study import load_study

    series = blocks((HOWTO / "study.md").read_text(), "yaml")[1]
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    (tmp_path / "studies").mkdir()
    path = tmp_path / "studies" / "my_tolerance_study.yaml"
    path.write_text(series)
    study = load_study(path)
    assert [run.title for run in study.runs][3:5] == ["stepping=fixed H: 2.5e-05", "stepping=adaptive: 0.01"]
    adaptive = study.runs[-1].scenario.coupling.step_control
    assert (adaptive["tolerance"], adaptive["absolute"], adaptive["max_step"]) == (1e-4, 1e-6, 2e-4)
