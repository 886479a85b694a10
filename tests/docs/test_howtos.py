"""The how-to guides' examples run as written, and print what the guides say they print.

Each guide's ``python`` blocks are run, in order, as one script in a fresh interpreter from the
checkout: the examples register an effect or a strategy, and a registry entry made here would
leak into the other tests (and the scenario schema is built from the registries when
``cosim.scenario`` is first imported). The guide's ``output`` block that follows its last
``python`` block is what the script must print.
"""
import re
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
    after_code = text[text.rindex("```python"):]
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


@pytest.mark.parametrize("name", ["add_effect.md", "add_strategy.md"])
def test_the_examples_run_as_written_and_print_what_the_guide_shows(name, project_fmus, tmp_path):
    stdout, printed = run_example(name, tmp_path)
    assert stdout == printed, f"docs/howto/{name}: the example now prints\n{stdout}"
