"""From a study file to its runs: read, validate, expand the axes, resolve every run's scenario.

Every problem is reported at once, as scenario files are (:mod:`cosim.spec`): first the
study file's own keys, then every run's scenario, each problem naming where in the study file the
offending key was set (``axes[1].values[2]``, ``set``, ``reference.run.set``, ...). A problem shared
by many runs is reported once with the number of runs it affects.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from fmus.build import content_hash

from ..errors import ScenarioError
from ..scenario import Scenario, dump_yaml, loader
from ..scenario.schema import is_fmu_path
from ..spec import Problems, describe, resolve
from . import schema


@dataclass
class Override:
    """One ``key.path = value`` and where in the study file it was set."""

    key: str
    value: Any  #: a YAML value
    source: str


@dataclass
class RunSpec:
    """One run of a study: its coordinates on the axes, its overrides, its resolved scenario."""

    labels: dict[str, str]  #: axis name -> label (text)
    #: axis name -> the axis value (a number for one-key and series axes; the label otherwise)
    values: dict[str, Any]
    overrides: list[Override]
    scenario: Scenario
    key: str = ""  #: cache key: see :func:`run_key`
    role: str = "run"  #: "run" or "reference"
    name: str = ""  #: a reference run's name
    series: dict[str, str] = field(default_factory=dict)  #: series axis name -> the label of the run's family
    keys: dict[str, str] = field(default_factory=dict)  #: one-key or series axis name -> the key path its value sets

    @property
    def title(self) -> str:
        return self.name or ", ".join(f"{name}={label}" for name, label in self.labels.items()) or "base"


@dataclass
class Study:
    """A resolved study file: ``data`` (defaults filled), the base scenario, the expanded runs."""

    data: dict[str, Any]
    path: Path
    base: dict[str, Any]  #: the base scenario file's raw data
    scenario_path: Path
    runs: list[RunSpec] = field(default_factory=list)
    reference_run: RunSpec | None = None

    @property
    def name(self) -> str:
        return str(self.data.get("name") or self.path.stem)

    @property
    def axis_names(self) -> list[str]:
        return [axis["name"] for axis in self.data["axes"]]

    def to_yaml(self) -> str:
        return dump_yaml(self.data)


def load_study(path: str | os.PathLike[str], fmu_identity: Callable[[Scenario], dict[str, str]] | None = None) -> Study:
    """Read, validate and expand a study file; raise :class:`ScenarioError` with every problem.

    ``fmu_identity(scenario) -> dict`` names the FMUs a run uses (part of the cache key); the
    default builds the project's FMUs when needed and hashes their sources (:func:`fmu_identity`).
    """
    path = Path(path)
    raw = loader.parse_yaml(loader.read_text(path), str(path))
    data, problems = resolve(schema.STUDY, raw, str(path))
    if problems:
        raise ScenarioError(problems, str(path))
    assert isinstance(data, dict), "the schema resolves a mapping wherever it finds no problem"
    schema.check_study(data, problems)
    if problems:
        raise ScenarioError(problems, str(path))
    scenario_path = (path.parent / data["scenario"]).resolve()
    if not scenario_path.is_file():
        raise ScenarioError([f"scenario: no such file {data['scenario']!r} (looked for {scenario_path})"], str(path))
    base = loader.read_scenario_file(scenario_path)
    study = Study(data, path, base, scenario_path)
    problems = Problems()
    study.runs = _expand(study, problems)
    if "run" in data["reference"]:
        ref = data["reference"]["run"]
        overrides = _fixed(study) + [Override(k, v, "reference.run.set") for k, v in ref["set"].items()]
        study.reference_run = _resolve_run(study, {}, {}, overrides, problems, role="reference")
        if study.reference_run is not None:
            study.reference_run.name = ref["name"]
    if problems:
        raise ScenarioError(_deduplicated(problems), str(path))
    identity = fmu_identity or globals()["fmu_identity"]
    for run in study.runs + ([study.reference_run] if study.reference_run else []):
        run.key = run_key(run.scenario, identity(run.scenario))
    return study


def _fixed(study: Study) -> list[Override]:
    return [Override(k, v, "set") for k, v in study.data["set"].items()]


@dataclass
class AxisPoint:
    """One point of an axis: its label, its value, its overrides; a series point also names its
    family and every point of a one-key or series axis the key its value sets."""

    label: str
    value: Any  #: a YAML value
    overrides: list[Override]
    series: str | None = None
    key: str | None = None


def axis_points(axis: dict[str, Any]) -> list[AxisPoint]:
    """Every point of one axis (a series axis: the points of every family, family by family)."""
    where = f"axes[{axis['_index']}]"
    if "key" in axis:
        return [
            AxisPoint(_label(v), v, [Override(axis["key"], v, f"{where}.values[{i}]")], key=axis["key"])
            for i, v in enumerate(axis["values"])
        ]
    if "zip" in axis:
        keys = list(axis["zip"])
        count = len(axis["zip"][keys[0]])
        points = []
        for i in range(count):
            values = [axis["zip"][k][i] for k in keys]
            label = ", ".join(_label(v) for v in values)
            points.append(
                AxisPoint(label, label, [Override(k, axis["zip"][k][i], f"{where}.zip.{k}[{i}]") for k in keys])
            )
        return points
    if "series" in axis:
        points = []
        for i, family in enumerate(axis["series"]):
            fixed = [Override(k, v, f"{where}.series[{i}].set") for k, v in family["set"].items()]
            for j, value in enumerate(family["values"]):
                varied = [Override(family["key"], value, f"{where}.series[{i}].values[{j}]")] + [
                    Override(k, values[j], f"{where}.series[{i}].zip.{k}[{j}]") for k, values in family["zip"].items()
                ]
                label = f"{family['label']}: {_label(value)}"
                points.append(AxisPoint(label, value, fixed + varied, family["label"], family["key"]))
        return points
    return [
        AxisPoint(
            case["label"], case["label"], [Override(k, v, f"{where}.cases[{i}].set") for k, v in case["set"].items()]
        )
        for i, case in enumerate(axis["cases"])
    ]


def _label(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return value if isinstance(value, str) else json.dumps(value)


def _expand(study: Study, problems: Problems) -> list[RunSpec]:
    axes = study.data["axes"]
    for i, axis in enumerate(axes):
        axis["_index"] = i
    per_axis = [axis_points(axis) for axis in axes]
    for axis in axes:
        del axis["_index"]
    runs = []
    for combination in itertools.product(*per_axis):
        named = list(zip((axis["name"] for axis in axes), combination))
        labels = {name: point.label for name, point in named}
        values = {name: point.value for name, point in named}
        overrides = _fixed(study) + [o for point in combination for o in point.overrides]
        run = _resolve_run(study, labels, values, overrides, problems)
        if run is not None:
            run.series = {name: point.series for name, point in named if point.series is not None}
            run.keys = {name: point.key for name, point in named if point.key is not None}
            runs.append(run)
    return runs


def _resolve_run(
    study: Study,
    labels: dict[str, str],
    values: dict[str, Any],
    overrides: list[Override],
    problems: Problems,
    role: str = "run",
) -> RunSpec | None:
    data = copy.deepcopy(study.base)
    title = ", ".join(f"{name}={label}" for name, label in labels.items()) or role
    local = []
    for override in overrides:
        try:
            parts, _ = loader.parse_override(f"{override.key}=")
            loader.apply_override(data, parts, override.value)
        except ScenarioError as exc:
            local += [f"{override.source}: {p}" for p in exc.problems]
    if local:
        problems.extend(local)
        return None
    _absolute_fmu_path(data, study.scenario_path.parent)
    try:
        scenario = loader.resolve_data(data, (), str(study.scenario_path), study.scenario_path.parent)
    except ScenarioError as exc:
        problems.extend(_attribute(p, overrides, title) for p in exc.problems)
        return None
    return RunSpec(labels, values, overrides, scenario, role=role)


def _attribute(problem: str, overrides: list[Override], title: str) -> str:
    """Prefix a scenario problem with the study-file place that set the key it names."""
    path = problem.split(":", 1)[0]
    best: Override | None = None
    for override in overrides:
        key = override.key
        if path == key or path.startswith(key + ".") or path.startswith(key + "["):
            if best is None or len(key) >= len(best.key):
                best = override
    if best is not None:
        return f"{best.source} ({best.key} = {describe(best.value)}): {problem}"
    return f"the scenario, in the run {title}: {problem}"


def _deduplicated(problems: list[str]) -> list[str]:
    counts: dict[str, int] = {}
    for p in problems:
        counts[p] = counts.get(p, 0) + 1
    return [p if n == 1 else f"{p} (in {n} runs)" for p, n in counts.items()]


def _absolute_fmu_path(data: dict[str, Any], base_dir: Path) -> None:
    """A foreign structure FMU's path made absolute in a run's scenario mapping, so the cache key
    names the file, not a path relative to the scenario (a project FMU keeps its name)."""
    structure = data.get("structure")
    if not isinstance(structure, dict):
        return
    fmu = structure.get("fmu")
    if isinstance(fmu, str) and is_fmu_path(fmu):
        path = Path(fmu).expanduser()
        structure["fmu"] = str((path if path.is_absolute() else base_dir / path).resolve())


def fmu_identity(scenario: Scenario) -> dict[str, str]:
    """What identifies the FMUs of a run: the project's FMUs by the content hash of their sources
    (``fmus.build.content_hash``, the hash their GUID is derived from), a foreign FMU by the SHA-256
    of its file."""
    identity = {"fluid": _cached_content_hash(scenario.fluid.fmu_name, content_hash)}
    structure = scenario.structure
    if structure is not None:
        identity["structure"] = (
            _file_hash(structure.path)
            if structure.path is not None
            else _cached_content_hash(structure.project_fmu or "fsi_structure", content_hash)
        )
    return identity


_CONTENT_HASHES: dict[str, str] = {}


def _cached_content_hash(name: str, content_hash: Callable[[str], str]) -> str:
    if name not in _CONTENT_HASHES:
        _CONTENT_HASHES[name] = content_hash(name)
    return _CONTENT_HASHES[name]


def _file_hash(path: str | os.PathLike[str]) -> str:
    path = Path(path)
    if not path.is_file():
        return f"missing:{path}"
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_key(scenario: Scenario, identity: dict[str, str]) -> str:
    """Cache key of a run: SHA-256 of its resolved scenario's digest and its FMUs' identity."""
    text = json.dumps({"scenario": scenario.digest, "fmus": identity}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()
