"""The documented Python API: its example in docs/reference/python_api.md runs as written."""

import os
import re

import pytest
from cosim_testing import ROOT, SEED

from cosim.api import load_results, simulate
from cosim.errors import ScenarioError


def test_the_documented_example_runs(project_fmus, monkeypatch):
    (example,) = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "reference" / "python_api.md").read_text(), re.S)
    monkeypatch.chdir(ROOT)  # the example names the scenario file relative to the checkout
    exec(compile(example, "docs/reference/python_api.md", "exec"), {})


def test_simulate_keeps_a_file_when_asked_and_reads_it_back(project_fmus, tmp_path):
    out = tmp_path / "kept.h5"
    result = simulate(SEED, ["end_time=1.0e-4", "output.snapshot_times=[]", "fluid.n_particles=100"], output=out)
    assert result.path == out and out.is_file() and result.complete
    again = load_results(out)
    assert again.summary is None and (again["interface/displacement"] == result["interface/displacement"]).all()
    assert again.scenario["end_time"] == 1.0e-4


def test_simulate_refuses_a_bad_override_before_running(tmp_path):
    with pytest.raises(ScenarioError, match="coupling.stepp: unknown key"):
        simulate(SEED, {"coupling.stepp": 1e-5}, output=tmp_path / "never.h5")
    assert not os.path.exists(tmp_path / "never.h5")


def test_simulate_refuses_overrides_given_as_one_string(tmp_path):
    with pytest.raises(ScenarioError, match=r"overrides = 'end_time=1e-4': must be a mapping .* \['end_time=1e-4'\]"):
        simulate(SEED, "end_time=1e-4", output=tmp_path / "never.h5")  # type: ignore[arg-type]
    assert not os.path.exists(tmp_path / "never.h5")
