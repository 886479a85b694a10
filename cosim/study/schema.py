"""The study file schema, written in the scenario spec language (:mod:`cosim.spec`).

A study is a base scenario, fixed overrides, axes to vary, repeats for timing, a reference and
what to analyse. Example (``studies/coupling_over_H.yaml`` is a complete one)::

    name: coupling_over_H
    scenario: ../scenarios/seed_piston.yaml     # relative to the study file
    set: {end_time: 0.01}                       # any key --set accepts, on every run
    axes:
      - name: scheme                            # a "cases" axis: several keys vary together
        cases:
          - {label: CSS, set: {coupling.strategy: serial_staggered, coupling.predictor: none}}
          - {label: implicit, set: {coupling.strategy: implicit}}
      - key: coupling.step                      # a one-key axis
        values: [4.0e-5, 2.0e-5, 1.0e-5]
      - zip: {fluid.n_particles: [500, 1000], fluid.courant: [0.3, 0.2]}   # keys zipped together
      - name: stepping                          # a "series" axis: the union of run families,
        series:                                 # each with its own overrides and its own key
          - {label: fixed H, key: coupling.step, values: [4.0e-5, 2.0e-5]}
          - {label: adaptive, set: {coupling.step_control.max_step: 1.0e-4},
             key: coupling.step_control.tolerance, values: [1.0e-3, 1.0e-4]}
    repeats: 3
    reference:
      run: {name: fine implicit, set: {coupling.strategy: implicit, coupling.step: 2.5e-6}}
    analysis: {refine: coupling.step, errors: [piston_max, piston_l2]}

Runs are the Cartesian product of the axes. Rules across keys (one axis form per axis, unique
names, the analysis naming real axes, ...) are in :func:`check_study`; the override keys and
values themselves are checked by resolving every run's scenario (:mod:`cosim.study.expand`).
"""

from __future__ import annotations

import difflib
from typing import Any

from ..spec import ABSENT, REQUIRED, Any_, ListOf, MapOf, Node, Problems, Scalar, Section, Toggle
from ..spec import reference_table as spec_reference_table

#: error measures the analysis can plot (name -> table column; see cosim.study.metrics)
ERROR_COLUMNS = {
    "piston_max": "piston_max_m",
    "piston_l2": "piston_l2_m",
    "interface_energy": "interface_energy_error_J",
    "rho_l1": "rho_l1",
    "u_l1": "u_l1",
    "p_l1": "p_l1",
}

#: how an axis value maps to the resolution h of the convergence fit
RESOLUTIONS = ("step", "count")

OVERRIDES = MapOf(Any_(), default={}, doc="key path -> value, as `--set key.path=value` takes (any scenario key)")

CASE = Section(
    {
        "label": Scalar(str, REQUIRED, "the case's name in tables and plots"),
        "set": MapOf(Any_(), REQUIRED, "key path -> value for this case"),
    },
    doc="one named combination of overrides",
)

SERIES = Section(
    {
        "label": Scalar(str, REQUIRED, "the family's name in tables and plots"),
        "set": MapOf(Any_(), {}, "key path -> value on every run of the family"),
        "key": Scalar(str, REQUIRED, "the key path the family varies"),
        "values": ListOf(Any_(), REQUIRED, "the values of `key`", min_items=1),
        "zip": MapOf(
            ListOf(Any_(), REQUIRED, "", min_items=1),
            {},
            "key path -> values that vary together with `key` (as long as `values`; e.g. an absolute "
            "floor that follows the tolerance)",
        ),
    },
    doc="one family of runs: overrides and a one-key sub-axis",
)

AXIS_FIELDS: dict[str, Node] = {
    "name": Scalar(
        str, ABSENT, "the axis' name in tables and plots (default: its key, the zipped keys joined by '+', or 'case')"
    ),
    "key": Scalar(str, ABSENT, "one key path varied over `values`"),
    "values": ListOf(Any_(), ABSENT, "the values of `key`", min_items=1),
    "zip": MapOf(
        ListOf(Any_(), REQUIRED, "", min_items=1),
        ABSENT,
        "key path -> values: the keys vary together (the i-th run of the axis takes the i-th value "
        "of every key; the lists have equal lengths)",
    ),
    "cases": ListOf(
        CASE, ABSENT, "named cases, each a set of overrides (e.g. a strategy with its own options)", min_items=1
    ),
    "series": ListOf(
        SERIES,
        ABSENT,
        "named run families, each its own overrides and its own one-key sub-axis (e.g. fixed steps "
        "over coupling.step beside adaptive ones over coupling.step_control.tolerance): the axis' runs "
        "are the union of the families, each family a curve of its own",
        min_items=1,
    ),
}

REFERENCE = Section(
    {
        "exact": Scalar(
            bool, False, "the exact Riemann solution (fluid fields at snapshots before any wave reaches a tube end)"
        ),
        "run": Toggle(
            Section(
                {
                    "name": Scalar(str, "reference", "the reference run's name in tables"),
                    "set": MapOf(
                        Any_(), REQUIRED, "overrides making the finer reference run (on top of the study's `set`)"
                    ),
                },
                doc="a named finer run",
            ),
            doc="a named finer run as the reference",
        ),
        "richardson": Toggle(
            Section(
                {
                    "axis": Scalar(str, REQUIRED, "the refinement axis (a one-key axis with numeric values)"),
                    "order": Scalar(
                        float,
                        None,
                        "the assumed order p of the leading error term; null: estimated from the three finest runs",
                        low=0.0,
                        low_open=True,
                        nullable=True,
                    ),
                },
                doc="Richardson extrapolation from the two finest runs of each group",
            ),
            doc="Richardson extrapolation along an axis",
        ),
    },
    default={},
    doc="what the errors are measured against; none given: only the interface energy error",
)

ANALYSIS = Section(
    {
        "refine": Scalar(str, ABSENT, "the axis of the error-against-resolution plots and the observed-order fit"),
        "resolution": Scalar(
            str,
            "step",
            "'step': the refine axis' value is the resolution h (e.g. coupling.step); "
            "'count': h = 1 / value (e.g. fluid.n_particles)",
            choices=RESOLUTIONS,
        ),
        "group_by": ListOf(
            Scalar(str, REQUIRED, ""),
            ABSENT,
            "axes whose combinations make one curve each (default: every axis but refine)",
            scalar_ok=True,
        ),
        "errors": ListOf(
            Scalar(str, REQUIRED, "", choices=tuple(ERROR_COLUMNS)),
            ABSENT,
            "error measures to plot (default: piston_max against a run or Richardson reference, "
            "rho_l1 against the exact one)",
            scalar_ok=True,
        ),
        "cost": Scalar(
            str,
            "time",
            "the cost axis of the Pareto plots and fronts: 'time' is the CPU time per run "
            "when runs shared cores (more than one at a time), else the wall time",
            choices=("time", "wall_time_s", "cpu_time_s", "fmu_calls_total"),
        ),
    },
    default={},
    doc="tables are always written; this chooses the plots and fits",
)

STUDY = Section(
    {
        "name": Scalar(str, ABSENT, "the study's name (default: the file's stem); names the output folder"),
        "description": Scalar(str, "", "free text"),
        "scenario": Scalar(str, REQUIRED, "the base scenario file (relative to the study file)"),
        "set": OVERRIDES,
        "axes": ListOf(
            Section(
                AXIS_FIELDS,
                doc="one axis of the study: `key` + `values`, or `zip`, or `cases`, or `series`",
                post=lambda axis, path, problems: _axis_form(axis, path, problems),
            ),  # defined below
            [],
            "axes to vary; runs are their Cartesian product",
        ),
        "repeats": Scalar(int, 1, "timed repeats per run (the table reports the median wall and CPU time)", low=1),
        "warmup": Scalar(bool, True, "one untimed one-step run per process first (imports, numba cache loads)"),
        "reference": REFERENCE,
        "analysis": ANALYSIS,
    },
    doc="an accuracy-cost study",
)


FORMS = ("key", "zip", "cases", "series")


def axis_keys(axis: dict[str, Any]) -> list[str]:
    """The key paths an axis varies."""
    if "key" in axis:
        return [axis["key"]]
    if "zip" in axis:
        return list(axis["zip"])
    if "series" in axis:
        return sorted({key for family in axis["series"] for key in [family["key"], *family["zip"], *family["set"]]})
    return sorted({key for case in axis.get("cases", []) for key in case["set"]})


def _axis_form(axis: dict[str, Any], path: str, problems: Problems) -> bool:
    """One axis form, complete; fills the axis' ``name``."""
    forms = [form for form in FORMS if form in axis]
    if len(forms) != 1:
        given = ", ".join(forms) or "none"
        problems.add(path, f"gives {given}; allowed: exactly one of `key` (with `values`), `zip`, `cases`, `series`")
        return False
    if "key" in axis and "values" not in axis:
        problems.add(f"{path}.values", "missing; `key` needs a list of values")
        return False
    if "values" in axis and "key" not in axis:
        problems.add(f"{path}.values", "given without `key`; allowed: `values` only with `key`")
        return False
    if "zip" in axis:
        lengths = {key: len(values) for key, values in axis["zip"].items()}
        if not lengths:
            problems.add(f"{path}.zip", "is empty; allowed: at least one key path -> values")
            return False
        if len(set(lengths.values())) > 1:
            problems.add(
                f"{path}.zip",
                "lists of unequal lengths ("
                + ", ".join(f"{k}: {n}" for k, n in lengths.items())
                + "); allowed: equal lengths",
            )
            return False
    for form in ("cases", "series"):
        labels = [entry["label"] for entry in axis.get(form, [])]
        twice = sorted({label for label in labels if labels.count(label) > 1})
        if twice:
            problems.add(f"{path}.{form}", f"labels {twice} appear more than once; allowed: unique labels")
            return False
    for i, family in enumerate(axis.get("series", [])):
        varied = [family["key"], *family["zip"]]
        if set(varied) & set(family["set"]):
            problems.add(
                f"{path}.series[{i}].set",
                f"sets {sorted(set(varied) & set(family['set']))}, which the family varies; allowed: other keys "
                "(the values go in `values` and `zip`)",
            )
            return False
        lengths = {key: len(values) for key, values in family["zip"].items() if len(values) != len(family["values"])}
        if lengths:
            problems.add(
                f"{path}.series[{i}].zip",
                f"lists of other lengths than values ({len(family['values'])}): "
                + ", ".join(f"{k}: {n}" for k, n in lengths.items())
                + "; allowed: as long as values",
            )
            return False
    axis["name"] = axis_name(axis)
    return True


def axis_name(axis: dict[str, Any]) -> str:
    if "name" in axis:
        return axis["name"]
    if "key" in axis:
        return axis["key"]
    if "zip" in axis:
        return "+".join(axis["zip"])
    return "series" if "series" in axis else "case"


def check_study(study: dict[str, Any], problems: Problems) -> None:
    """Rules across keys (run once every key is valid); fills the analysis defaults."""
    names = [axis["name"] for axis in study["axes"]]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        problems.add("axes", f"axis names {twice} appear more than once; allowed: unique names (set `name`)")
    reference = study["reference"]
    kinds = [k for k in ("exact", "run", "richardson") if reference.get(k) not in (None, False)]
    if len(kinds) > 1:
        problems.add("reference", f"gives {', '.join(kinds)}; allowed: at most one of exact, run, richardson")
    richardson = reference.get("richardson")
    if richardson is not None:
        _check_axis_name("reference.richardson.axis", richardson["axis"], names, problems)
        axis = next((a for a in study["axes"] if a["name"] == richardson["axis"]), None)
        if axis is not None and "series" in axis:
            problems.add(
                "reference.richardson.axis",
                f"{axis['name']!r} is a series axis; allowed: a one-key axis (`key` + `values`): Richardson "
                "extrapolates along one key",
            )
        elif axis is not None:
            _check_refinement(axis, "reference.richardson.axis", 3 if richardson["order"] is None else 2, problems)
    analysis = study["analysis"]
    if "refine" in analysis:
        _check_axis_name("analysis.refine", analysis["refine"], names, problems)
        axis = next((a for a in study["axes"] if a["name"] == analysis["refine"]), None)
        if axis is not None:
            _check_refinement(axis, "analysis.refine", 2, problems)
    for name in analysis.get("group_by", []):
        _check_axis_name("analysis.group_by", name, names, problems)
    if "errors" not in analysis:
        analysis["errors"] = ["rho_l1"] if reference.get("exact") else ["piston_max"]


def _check_axis_name(path: str, name: str, names: list[str], problems: Problems) -> None:
    if name not in names:
        near = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        problems.add(
            path, f"{name!r} is not an axis of this study{hint}; allowed: {', '.join(map(repr, names)) or 'none'}"
        )


def _check_refinement(axis: dict[str, Any], path: str, at_least: int, problems: Problems) -> None:
    if "series" in axis:
        for family in axis["series"]:
            _check_values(f"{axis['name']!r} (series {family['label']!r})", family["values"], path, at_least, problems)
        return
    if "key" not in axis:
        problems.add(
            path, f"{axis['name']!r} is a zip/cases axis; allowed: a one-key axis (`key` + `values`) or a series axis"
        )
        return
    _check_values(repr(axis["name"]), axis["values"], path, at_least, problems)


def _check_values(what: str, values: list[Any], path: str, at_least: int, problems: Problems) -> None:
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in values):
        problems.add(path, f"{what} has values {values!r}; allowed: numbers > 0")
    elif len(set(values)) < at_least:
        problems.add(path, f"{what} has {len(set(values))} distinct value(s); allowed: at least {at_least}")


def reference_table() -> str:
    """The study file reference as a markdown table, generated from this schema."""
    return spec_reference_table(STUDY)
