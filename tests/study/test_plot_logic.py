"""What a study's plots say: which points are in the asymptotic range, which cost is plotted, the
labels and the titles in words. No pixels: the figure's texts are read back before it is saved."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from cosim.study import plots, report, words
from cosim.study.analysis import FLOOR_ORDER, asymptotic_range

H = np.array([1.6e-4, 8e-5, 4e-5, 2e-5, 1e-5])


def test_a_power_law_is_asymptotic_over_every_point():
    found = asymptotic_range(H, 3.0 * H**2)
    assert found.h == tuple(H) and found.floor_below is None and found.why_none == ""
    assert found.fit.order == pytest.approx(2.0, abs=1e-12)


def test_the_finest_points_at_a_floor_are_left_out():
    """e = h^2 down to a floor the finest point sits on: the finest pair's local order is 0 <
    FLOOR_ORDER; the range is the four coarsest, the order theirs."""
    e = np.maximum(1e4 * H**2, 4e-6)
    found = asymptotic_range(H, e)
    assert found.h == tuple(H[:4]) and found.floor_below == H[3]
    assert found.fit.order == pytest.approx(2.0, abs=1e-12)


def test_a_floor_reached_gradually_leaves_no_agreeing_orders():
    e = 1e4 * H**2 + 1e-5  # local orders 1.85, 1.51, 0.89, 0.35
    local = np.log(e[:-1] / e[1:]) / np.log(H[:-1] / H[1:])
    assert local[-1] < FLOOR_ORDER < local[-2]
    found = asymptotic_range(H, e)
    assert found.fit is None and found.floor_below == H[3]
    assert found.why_none == "local orders 1.85, 1.51, 0.89 (coarsest first) disagree: not asymptotic"


@pytest.mark.parametrize(
    "e,why",
    [
        (np.array([1.0, 0.25, 0.2, 0.0125, 0.003]), "local orders 2.00, 0.32, 4.00, 2.06 (coarsest first) disagree"),
        (np.array([1.0, 1.1, 0.9, 1.0, 1.2]), "the error does not fall with h at any resolution"),
        (np.array([1.0, 0.25, math.nan, math.nan, -1.0]), "2 resolution(s) with a finite, positive error"),
    ],
)
def test_no_asymptotic_range_says_why(e, why):
    found = asymptotic_range(H, e)
    assert found.h == () and found.fit is None and why in found.why_none


def test_agreeing_orders_with_a_coarse_outlier_leave_the_outlier_out():
    e = np.array([1.0, 0.9, 0.9 / 4, 0.9 / 16, 0.9 / 64])  # local orders 0.15, 2, 2, 2
    found = asymptotic_range(H, e)
    assert found.h == tuple(H[1:]) and found.fit.order == pytest.approx(2.0)


@pytest.mark.parametrize(
    "configured,concurrency,column",
    [
        ("time", [1, 1], "wall_time_s"),
        ("time", [2, 2], "cpu_time_s"),
        ("time", [1, math.nan, 2], "cpu_time_s"),
        ("wall_time_s", [2], "wall_time_s"),
        ("fmu_calls_total", [2], "fmu_calls_total"),
    ],
)
def test_the_cost_is_cpu_time_whenever_runs_share_cores(configured, concurrency, column):
    assert report.cost_column(configured, [{"concurrency": c} for c in concurrency]) == column


def test_the_cost_label_says_which_time_and_why():
    assert plots.cost_label("cpu_time_s", [2]) == (
        "CPU time per run [s] (runs shared cores: their wall times distort each other)"
    )
    assert plots.cost_label("wall_time_s", [1]).endswith("(one run at a time)")
    assert "distorted" in plots.cost_label("wall_time_s", [2])


@pytest.mark.parametrize(
    "key,value,text",
    [
        ("coupling.step", 1.2e-5, "H = 1.2e-05 s"),
        ("fluid.n_particles", 500, "N = 500"),
        ("coupling.step_control.tolerance", 1e-3, "tol = 0.001"),
        ("fluid.kernel", "quartic", "kernel = quartic"),
    ],
)
def test_a_point_is_labelled_with_its_axis_value(key, value, text):
    assert words.value_text(key, value) == text


def _study_and_report(e_css, e_p2, concurrency=2):
    """A two-scheme study over H with a run reference, as the report builds it."""
    runs, rows = [], []
    for scheme, errors in (("CSS", e_css), ("CSS + P2", e_p2)):
        for h, err in zip(H, errors):
            runs.append(
                SimpleNamespace(
                    values={"scheme": scheme, "coupling.step": float(h)},
                    labels={"scheme": scheme, "coupling.step": f"{h:g}"},
                    series={},
                    keys={"coupling.step": "coupling.step"},
                )
            )
            rows.append(
                {
                    "role": "run",
                    "status": "ok",
                    "piston_max_m": float(err),
                    "cpu_time_s": 1e-5 / float(h),
                    "wall_time_s": 2e-5 / float(h),
                    "concurrency": concurrency,
                }
            )
    cfg = {"refine": "coupling.step", "resolution": "step", "errors": ["piston_max"], "cost": "time"}
    study = SimpleNamespace(
        name="s",
        axis_names=["scheme", "coupling.step"],
        runs=runs,
        data={"description": "CSS against CSS + P2 over H", "analysis": cfg, "reference": {"run": {"name": "fine"}}},
    )
    rep = report.StudyReport(
        "s", rows, [], "the run 'fine' (coupling.step=1e-6)", cost=report.cost_column("time", rows)
    )
    for row in rows:
        row["pareto_piston_max"] = True
    rep.orders["piston_max"] = report._orders(
        list(zip(runs, rows)),
        "piston_max_m",
        ["scheme"],
        "coupling.step",
        "step",
        "at the reference's floor finer than {at}",
    )
    return study, rep


def _drawn(monkeypatch, study, rep, tmp_path):
    """Each figure's axes as plot_study leaves them, before saving."""
    axes = []
    monkeypatch.setattr(plots, "_save", lambda plt, fig, ax, path: (ax.legend(), axes.append(ax), path)[-1])
    plots.plot_study(study, rep, tmp_path)
    return axes


def test_the_plots_say_what_they_show(monkeypatch, tmp_path):
    floor = np.maximum(1e4 * H**2, 4e-6)
    study, rep = _study_and_report(10.0 * H, floor)
    pareto, order = _drawn(monkeypatch, study, rep, tmp_path)
    assert {t.get_text() for t in pareto.texts} == {f"H = {h:g} s" for h in H}
    assert pareto.get_xlabel().startswith("CPU time per run [s] (runs shared cores")
    assert pareto.get_title().startswith("What the largest piston displacement error costs\nCSS against CSS + P2")
    assert "piston_max" not in pareto.get_title() + order.get_title()
    assert order.get_title().startswith("How the largest piston displacement error falls with the coupling step")
    assert order.get_xlabel() == "coupling step H [s]"
    legend = [t.get_text() for t in order.get_legend().get_texts()]
    assert legend[0] == "CSS: p = 1.00 from H = 0.00016 s to H = 1e-05 s"
    assert legend[1] == (
        "CSS + P2: p = 2.00 from H = 0.00016 s to H = 2e-05 s; at the reference's floor finer than H = 2e-05 s"
    )
    dashed = [line for line in order.get_lines() if line.get_linestyle() == "--"]
    assert [tuple(line.get_xdata()) for line in dashed] == [(1e-5, 1.6e-4), (2e-5, 1.6e-4)]


def test_without_an_asymptotic_range_no_order_is_drawn_and_the_legend_says_why(monkeypatch, tmp_path):
    study, rep = _study_and_report(np.array([1.0, 0.25, 0.2, 0.0125, 0.003]), 1e-7 * np.ones(5), concurrency=1)
    pareto, order = _drawn(monkeypatch, study, rep, tmp_path)
    assert pareto.get_xlabel() == "wall time per run [s], median of the repeats (one run at a time)"
    legend = [t.get_text() for t in order.get_legend().get_texts()]
    assert legend[0].startswith("CSS: no order (local orders 2.00, 0.32, 4.00, 2.06 (coarsest first) disagree")
    assert legend[1] == "CSS + P2: no order (at the reference's floor finer than H = 0.00016 s)"
    assert not [line for line in order.get_lines() if line.get_linestyle() == "--"]
