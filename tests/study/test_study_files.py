"""Study files: axis expansion (product, zip, cases), cache keys, and every validation message."""

import pytest
from study_testing import RIGID, SEED

from cosim.cli import main
from cosim.errors import ScenarioError
from cosim.study import load_study
from cosim.study.report import group_label


def test_axes_expand_to_their_cartesian_product_with_labels_and_values(study_file):
    path = study_file(f"""
        scenario: {SEED}
        set: {{end_time: 2.0e-3}}
        axes:
          - name: scheme
            cases:
              - {{label: CSS, set: {{coupling.strategy: serial_staggered, coupling.predictor: none}}}}
              - {{label: sub x4, set: {{coupling.strategy: subcycled, coupling.fluid_substeps: 4}}}}
          - key: coupling.step
            values: [4.0e-5, 2.0e-5, 1.0e-5]
          - zip: {{fluid.n_particles: [200, 400], fluid.courant: [0.3, 0.2]}}
        """)
    study = load_study(path)
    assert study.axis_names == ["scheme", "coupling.step", "fluid.n_particles+fluid.courant"]
    assert len(study.runs) == 2 * 3 * 2
    first, last = study.runs[0], study.runs[-1]
    assert first.labels == {"scheme": "CSS", "coupling.step": "4e-05", "fluid.n_particles+fluid.courant": "200, 0.3"}
    assert first.values["coupling.step"] == 4e-5
    assert last.title == "scheme=sub x4, coupling.step=1e-05, fluid.n_particles+fluid.courant=400, 0.2"
    data = last.scenario.data
    assert data["coupling"]["strategy"] == "subcycled" and data["coupling"]["fluid_substeps"] == 4
    assert data["coupling"]["step"] == 1e-5 and data["end_time"] == 2e-3
    assert data["fluid"]["n_particles"] == 400 and data["fluid"]["courant"] == 0.2
    # zipped keys vary together: no run pairs 200 particles with Courant 0.2
    pairs = {(r.scenario.fluid.n_particles, r.scenario.data["fluid"]["courant"]) for r in study.runs}
    assert pairs == {(200, 0.3), (400, 0.2)}
    assert len({r.key for r in study.runs}) == len(study.runs)


def test_cache_key_is_the_resolved_scenario_not_its_spelling(study_file):
    """The same resolved scenario, reached by different overrides, has the same key; any change differs."""
    a = load_study(study_file(f"scenario: {SEED}\nset: {{coupling.step: 1.0e-5}}\n", "a.yaml"))
    b = load_study(
        study_file(f"scenario: {SEED}\nset: {{coupling: {{step: 1.0e-5, predictor: second_order}}}}\n", "b.yaml")
    )
    c = load_study(study_file(f"scenario: {SEED}\nset: {{coupling.step: 2.0e-5}}\n", "c.yaml"))
    assert a.runs[0].key == b.runs[0].key  # the seed file already says second_order
    assert a.runs[0].key != c.runs[0].key
    assert a.runs[0].key != a.runs[0].scenario.digest  # the FMUs' identity is part of it


def test_reference_run_is_the_base_with_its_overrides(study_file):
    study = load_study(
        study_file(f"""
        scenario: {SEED}
        set: {{end_time: 2.0e-3}}
        axes: [{{key: coupling.step, values: [2.0e-5, 1.0e-5]}}]
        reference: {{run: {{name: fine, set: {{coupling.strategy: implicit, coupling.step: 2.5e-6}}}}}}
        """)
    )
    ref = study.reference_run
    assert ref.role == "reference" and ref.title == "fine" and ref.scenario.coupling.strategy == "implicit"
    assert ref.scenario.timing.H == 2.5e-6 and ref.scenario.timing.t1 == 2e-3


def problems_of(path):
    with pytest.raises(ScenarioError) as info:
        load_study(path)
    return info.value.problems


def test_study_file_mistakes_are_all_reported_at_once(study_file):
    problems = problems_of(
        study_file(f"""
        scenario: {SEED}
        repeat: 3
        axes:
          - key: coupling.step
          - key: coupling.step
            zip: {{fluid.n_particles: [1, 2]}}
          - zip: {{fluid.n_particles: [100, 200], fluid.courant: [0.3]}}
          - cases: [{{label: a, set: {{}}}}, {{label: a, set: {{}}}}]
        reference: {{exact: true, richardson: {{axis: coupling.stepp}}}}
        analysis: {{errors: [piston_maxx]}}
        """)
    )
    assert (
        "repeat: unknown key (value 3); did you mean 'repeats'? allowed keys: name, description, scenario, set, "
        "axes, repeats, warmup, reference, analysis" in problems
    )
    assert "axes[0].values: missing; `key` needs a list of values" in problems
    assert (
        "axes[1]: gives key, zip; allowed: exactly one of `key` (with `values`), `zip`, `cases`, `series`" in problems
    )
    assert (
        "axes[2].zip: lists of unequal lengths (fluid.n_particles: 2, fluid.courant: 1); allowed: equal lengths"
        in problems
    )
    assert "axes[3].cases: labels ['a'] appear more than once; allowed: unique labels" in problems
    assert any(
        p.startswith("analysis.errors[0]: 'piston_maxx' is not allowed; allowed: one of 'piston_max'")
        and "did you mean 'piston_max'?" in p
        for p in problems
    )
    assert len(problems) == 6  # the cross-key rules wait for the keys to be valid


def test_cross_key_rules(study_file):
    problems = problems_of(
        study_file(f"""
        scenario: {SEED}
        axes:
          - {{key: coupling.step, values: [2.0e-5, 1.0e-5]}}
          - {{name: scheme, cases: [{{label: a, set: {{coupling.predictor: none}}}}]}}
        reference: {{exact: true, richardson: {{axis: coupling.stepp}}}}
        analysis: {{refine: scheme, group_by: [schem]}}
        """)
    )
    assert "reference: gives exact, richardson; allowed: at most one of exact, run, richardson" in problems
    assert (
        "reference.richardson.axis: 'coupling.stepp' is not an axis of this study; did you mean 'coupling.step'?; "
        "allowed: 'coupling.step', 'scheme'" in problems
    )
    assert (
        "analysis.refine: 'scheme' is a zip/cases axis; allowed: a one-key axis (`key` + `values`) or a series axis"
        in problems
    )
    assert any(p.startswith("analysis.group_by: 'schem' is not an axis") for p in problems)
    problems = problems_of(
        study_file(
            f"""
        scenario: {SEED}
        axes: [{{key: coupling.step, values: [2.0e-5, 1.0e-5]}}]
        reference: {{richardson: {{axis: coupling.step}}}}
        """,
            "r.yaml",
        )
    )
    assert problems == ["reference.richardson.axis: 'coupling.step' has 2 distinct value(s); allowed: at least 3"]


def test_scenario_problems_name_the_place_in_the_study_file(study_file):
    problems = problems_of(
        study_file(f"""
        scenario: {SEED}
        set: {{coupling.stepp: 1.0e-5}}
        axes:
          - key: coupling.step
            values: [2.0e-5, -1.0, 3.0e-5]
          - name: scheme
            cases:
              - {{label: CSS, set: {{coupling.strategy: serial_staggered}}}}
              - {{label: bad, set: {{coupling.strategy: serial_staggered, coupling.fluid_substeps: 2}}}}
        """)
    )
    # the scenario's own message, prefixed with where the study set the key; once per distinct problem
    # (not in the 2 runs where coupling.step is invalid: the scenario engine stops at that one)
    assert any(
        p.startswith(
            "set (coupling.stepp = 1e-05): coupling.stepp: unknown key (value 1e-05); did you mean "
            "'step'? allowed keys: "
        )
        and p.endswith(" (in 4 runs)")
        for p in problems
    ), problems
    assert (
        "axes[0].values[1] (coupling.step = -1.0): coupling.step: -1.0 is out of range; allowed: a number > 0 "
        "(in 2 runs)"
    ) in problems
    assert any(
        p.startswith("axes[1].cases[1].set (coupling.fluid_substeps = 2): coupling.fluid_substeps: unknown key")
        for p in problems
    )
    # 3e-5 does not divide the seed's 30 ms into whole steps? it does (1000): no problem for it
    assert not any("values[2]" in p for p in problems)


def test_missing_scenario_and_bad_override_key(study_file, tmp_path):
    assert problems_of(study_file("scenario: nowhere.yaml\n")) == [
        f"scenario: no such file 'nowhere.yaml' (looked for {tmp_path / 'nowhere.yaml'})"
    ]
    problems = problems_of(study_file(f"scenario: {RIGID}\nset: {{'fluid.regions[7].rho': 2.0}}\n", "k.yaml"))
    assert problems == [
        "set: --set fluid.regions[7].rho: no item [7] at fluid.regions (a list of 2); allowed: [0] .. [1]"
    ]


def test_cli_reports_problems_and_lists_runs(study_file, capsys, tmp_path):
    bad = study_file(f"scenario: {SEED}\naxes: [{{key: coupling.step, values: [0.0]}}]\n", "bad.yaml")
    assert main(["study", str(bad)]) == 1
    err = capsys.readouterr().err
    assert (
        "cosim study: " in err and "axes[0].values[0] (coupling.step = 0.0): coupling.step: 0.0 is out of range" in err
    )
    good = study_file(f"scenario: {SEED}\naxes: [{{key: coupling.step, values: [2.0e-5, 1.0e-5]}}]\n", "good.yaml")
    assert main(["study", str(good), "--list", "-o", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "2 run(s) + 0 reference; 2 to execute, 0 cached" in out and "coupling.step=2e-05: to execute" in out
    assert not (tmp_path / "out").exists()
    assert main(["study", "--schema"]) == 0
    assert "| `reference.richardson.order` |" in capsys.readouterr().out


SERIES_AXIS = """
          - name: stepping
            series:
              - {label: fixed H, key: coupling.step, values: [4.0e-5, 2.0e-5]}
              - label: adaptive
                set: {coupling.step_control: {max_step: 1.0e-4}}
                key: coupling.step_control.tolerance
                values: [1.0e-3, 1.0e-4, 1.0e-5]
                zip: {coupling.step_control.absolute: [1.0e-6, 1.0e-7, 1.0e-8]}
"""


def test_a_series_axis_is_the_union_of_its_families(study_file):
    """Fixed steps over H beside adaptive runs over the tolerance: each family its own key, its
    own overrides, its own curve; the other axes multiply the union."""
    study = load_study(
        study_file(
            f"""
        scenario: {SEED}
        set: {{end_time: 2.0e-3}}
        axes:{SERIES_AXIS}
          - {{name: scheme, cases: [{{label: CSS, set: {{coupling.predictor: none}}}}, {{label: P2, set: {{}}}}]}}
        analysis: {{refine: stepping}}
        """
        )
    )
    assert len(study.runs) == (2 + 3) * 2
    fixed, adaptive = study.runs[0], study.runs[2 * 2]
    assert fixed.labels["stepping"] == "fixed H: 4e-05" and fixed.values["stepping"] == 4e-5
    assert fixed.series == {"stepping": "fixed H"} and fixed.keys == {"stepping": "coupling.step"}
    assert fixed.scenario.coupling.step_control is None and fixed.scenario.timing.H == 4e-5
    assert adaptive.labels == {"stepping": "adaptive: 0.001", "scheme": "CSS"}
    assert adaptive.keys["stepping"] == "coupling.step_control.tolerance"
    control = adaptive.scenario.coupling.step_control
    assert (control["tolerance"], control["absolute"], control["max_step"]) == (1e-3, 1e-6, 1e-4)
    assert adaptive.scenario.timing.H == 1e-5  # the base's step: the first step
    assert len({r.key for r in study.runs}) == len(study.runs)
    # one curve per family and scheme
    curves = {group_label(run, ["scheme"], "stepping") for run in study.runs}
    assert curves == {"fixed H, CSS", "fixed H, P2", "adaptive, CSS", "adaptive, P2"}


def test_series_mistakes_are_refused_with_what_is_allowed(study_file):
    problems = problems_of(
        study_file(f"""
        scenario: {SEED}
        axes:
          - name: stepping
            series:
              - {{label: a, key: coupling.step, values: [2.0e-5], set: {{coupling.step: 1.0e-5}}}}
          - series: [{{label: z, key: coupling.step, values: [2.0e-5, 1.0e-5], zip: {{end_time: [1.0]}}}}]
          - series: [{{label: b, key: coupling.step, values: [1]}}, {{label: b, key: end_time, values: [1]}}]
          - series: [{{label: c, values: [1]}}]
        """)
    )
    assert (
        "axes[0].series[0].set: sets ['coupling.step'], which the family varies; allowed: other keys (the "
        "values go in `values` and `zip`)" in problems
    )
    assert (
        "axes[1].series[0].zip: lists of other lengths than values (2): end_time: 1; allowed: as long as values"
        in problems
    )
    assert "axes[2].series: labels ['b'] appear more than once; allowed: unique labels" in problems
    assert any(p.startswith("axes[3].series[0].key: missing") for p in problems), problems
    problems = problems_of(
        study_file(
            f"""
        scenario: {SEED}
        axes:{SERIES_AXIS}
        reference: {{richardson: {{axis: stepping}}}}
        analysis: {{refine: stepping}}
        """,
            "r.yaml",
        )
    )
    assert problems == [
        "reference.richardson.axis: 'stepping' is a series axis; allowed: a one-key axis (`key` + `values`): "
        "Richardson extrapolates along one key"
    ]
    adaptive = "{label: adaptive, key: coupling.step_control.tolerance, values: [0.0, 1.0e-3]}"
    fixed = "{label: fixed H, key: coupling.step, values: [2.0e-5]}"
    refined = (
        f"scenario: {SEED}\naxes: [{{name: stepping, series: [{fixed}, {adaptive}]}}]\nanalysis: {{refine: stepping}}\n"
    )
    problems = problems_of(study_file(refined, "v.yaml"))
    assert "analysis.refine: 'stepping' (series 'fixed H') has 1 distinct value(s); allowed: at least 2" in problems
    problems = problems_of(
        study_file(f"scenario: {SEED}\naxes: [{{name: stepping, series: [{adaptive}]}}]\n", "w.yaml")
    )
    assert any(
        p.startswith(
            "axes[0].series[0].values[0] (coupling.step_control.tolerance = 0.0): "
            "coupling.step_control.tolerance: 0.0 is out of range"
        )
        for p in problems
    ), problems
