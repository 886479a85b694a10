"""Run scenarios from Python (a notebook, a script) and get the results back as arrays.

.. code-block:: python

    from cosim.api import simulate

    result = simulate("scenarios/seed_piston.yaml", {"end_time": 2.0e-3, "fluid.n_particles": 200})
    result.summary.complete                        # True
    t, q = result["interface/time"], result["interface/displacement"]
    result.group("interface")                      # {"time": array, "displacement": array, ...}
    result.units["interface/displacement"]         # "m"

:func:`simulate` takes a scenario file, a scenario mapping (as a file would hold it) or a resolved
:class:`~cosim.scenario.Scenario`, with overrides as a mapping ``{key path: value}`` (the keys
``--set`` takes) or as ``"key.path=value"`` strings. Without ``output`` the results file is written
to a temporary folder, read and deleted; with it the file stays. :func:`load_results` reads a
results file written before. A run that fails raises as :func:`cosim.master.run` does (a
:class:`~cosim.errors.ScenarioError` before anything runs, a :class:`~cosim.errors.CosimError`
such as a divergence after).
"""

from __future__ import annotations

import copy
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence, Union

import h5py
import numpy as np
import numpy.typing as npt
import yaml

from .errors import ScenarioError
from .master import run
from .results import read_results, units_of
from .run_report import RunSummary
from .scenario import Scenario, resolve_data
from .scenario.loader import apply_override, parse_override, read_scenario_file

PathLike = Union[str, os.PathLike[str]]  #: a file or folder: ``"runs/a.h5"``, ``Path("runs/a.h5")``
#: what :func:`simulate` runs: a scenario file, a scenario mapping, or a resolved scenario
ScenarioLike = Union[PathLike, Mapping[str, Any], Scenario]
#: overrides: ``{key path: value}``, or ``"key.path=value"`` strings (the text ``--set`` takes)
Overrides = Union[Mapping[str, Any], Sequence[str]]
FloatArray = npt.NDArray[np.float64]  #: a results dataset (every dataset a run writes is float64)


@dataclass
class Results:
    """A run's results as arrays: ``results["interface/displacement"]``, ``results.group("energy")``."""

    arrays: dict[str, FloatArray]  #: results path (``"interface/time"``) -> array
    attrs: dict[str, Any]  #: the file's root attributes (``complete``, ``reason``, ``scenario_yaml``, ...)
    units: dict[str, str] = field(default_factory=dict)  #: results path -> unit
    summary: RunSummary | None = None  #: the run's summary (None for a file read with :func:`load_results`)
    path: Path | None = None  #: the results file, when it was kept

    def __getitem__(self, key: str) -> FloatArray:
        return self.arrays[key]

    def __contains__(self, key: str) -> bool:
        return key in self.arrays

    def group(self, name: str) -> dict[str, FloatArray]:
        """The datasets directly in the group ``name`` (``"interface"``, ``"energy/balance"``), by name."""
        prefix = name.strip("/") + "/"
        return {
            key[len(prefix) :]: value
            for key, value in self.arrays.items()
            if key.startswith(prefix) and "/" not in key[len(prefix) :]
        }

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))

    @property
    def scenario(self) -> dict[str, Any]:
        """The resolved scenario the file records (a plain mapping)."""
        recorded: dict[str, Any] = yaml.safe_load(self.attrs["scenario_yaml"])
        return recorded


def load_results(path: PathLike, summary: RunSummary | None = None) -> Results:
    """Read a results file into :class:`Results` (arrays, attributes and units)."""
    data = read_results(path)
    attrs = data.pop("attrs")
    units: dict[str, str] = {}

    def record_unit(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Dataset):
            units[name] = units_of(obj)

    with h5py.File(path, "r") as f:
        f.visititems(record_unit)
    return Results(data, attrs, units, summary, Path(path))


def simulate(
    scenario: ScenarioLike,
    overrides: Overrides = (),
    *,
    output: PathLike | None = None,
    overwrite: bool = False,
    progress: bool = False,
    base_dir: PathLike | None = None,
) -> Results:
    """Resolve ``scenario`` with ``overrides``, run it, and return its :class:`Results`.

    ``scenario``: a path, a mapping (relative FMU paths in it are relative to ``base_dir``, default
    the working folder) or a :class:`~cosim.scenario.Scenario`. ``output``: the results file to
    keep (``overwrite`` replaces an existing one); without it the file is temporary.
    """
    resolved = _resolve(scenario, overrides, base_dir)
    if output is not None:
        summary = run(resolved, output=output, overwrite=overwrite, progress=progress)
        return load_results(output, summary)
    with tempfile.TemporaryDirectory(prefix="cosim-simulate-") as folder:
        path = Path(folder) / "results.h5"
        summary = run(resolved, output=path, progress=progress)
        results = load_results(path, summary)
    results.path = None
    return results


def _resolve(scenario: ScenarioLike, overrides: Overrides, base_dir: PathLike | None) -> Scenario:
    if isinstance(overrides, str):  # a str is a sequence too: of one-letter "overrides"
        raise ScenarioError(
            [
                f"overrides = {overrides!r}: must be a mapping {{key path: value}} or a list of "
                f"'key.path=value' strings, e.g. [{overrides!r}]"
            ],
            "simulate",
        )
    path: Path | None
    if isinstance(scenario, Scenario):
        data, source, base_dir, path = scenario.mapping(), scenario.source, scenario.base_dir, scenario.path
    elif isinstance(scenario, Mapping):
        data, source, path = copy.deepcopy(dict(scenario)), "scenario mapping", None
    else:
        path = Path(scenario)
        data, source, base_dir = read_scenario_file(path), str(path), path.parent
    texts = list(overrides) if not isinstance(overrides, Mapping) else []
    if isinstance(overrides, Mapping):
        for key, value in overrides.items():  # the value as it is: no YAML text in between
            parts, _ = parse_override(f"{key}=")
            apply_override(data, parts, copy.deepcopy(value))
    return resolve_data(data, texts, source, base_dir, path)
