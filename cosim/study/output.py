"""Writing a study's table: ``<name>.csv``, ``<name>.h5``, ``<name>_orders.csv`` and ``<name>.md``.

HDF5 layout::

    /           attrs: study (name), study_yaml, reference, notes (JSON), created, version_fsi_fmi
    /runs/<column>     one dataset per table column (float64, or UTF-8 strings), one row per run
    /orders/<error>    attrs: JSON {group: {order, points, local, h, e, asymptotic}}
"""

from __future__ import annotations

import csv
import datetime
import json
import math
import os
from pathlib import Path
from typing import Sequence

import h5py
import numpy as np

from .. import __version__
from .report import StudyReport
from .schema import ERROR_COLUMNS


def _cell(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def write_csv(report: StudyReport, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(report.columns)
        for row in report.rows:
            writer.writerow([_cell(row.get(c, "")) for c in report.columns])
    return path


def write_orders_csv(report: StudyReport, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(
            [
                "error",
                "group",
                "observed_order",
                "points",
                "successive_orders",
                "asymptotic_order",
                "asymptotic_points",
                "no_asymptotic_order_because",
            ]
        )
        for error, groups in report.orders.items():
            for group, fit in groups.items():
                asymptotic = fit["asymptotic"]
                writer.writerow(
                    [
                        error,
                        group,
                        _cell(fit["order"]),
                        fit["points"],
                        " ".join(f"{p:.4f}" for p in fit["local"]),
                        _cell(asymptotic["order"]),
                        len(asymptotic["h"]),
                        asymptotic["why_none"],
                    ]
                )
    return path


def write_hdf5(report: StudyReport, path: str | os.PathLike[str], study_yaml: str) -> Path:
    path = Path(path)
    with h5py.File(path, "w") as f:
        f.attrs.update(
            study=report.name,
            study_yaml=study_yaml,
            reference=report.reference,
            notes=json.dumps(report.notes),
            richardson_orders=json.dumps(report.richardson_orders),
            created=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            version_fsi_fmi=__version__,
        )
        runs = f.create_group("runs")
        for column in report.columns:
            values = [row.get(column, "") for row in report.rows]
            if all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, str) for v in values):
                runs.create_dataset(column, data=np.asarray(values, dtype="f8"))
            else:
                runs.create_dataset(column, data=[_cell(v) for v in values], dtype=h5py.string_dtype())
        orders = f.create_group("orders")
        for error, groups in report.orders.items():
            orders.create_group(error).attrs["fits"] = json.dumps(groups, default=float)
    return path


def _fmt(value: object) -> str:
    if isinstance(value, bool):
        return "yes" if value else ""
    if isinstance(value, float):
        return "—" if math.isnan(value) else f"{value:.3g}"
    return str(value)


def write_markdown(
    report: StudyReport, path: str | os.PathLike[str], axis_names: Sequence[str], errors: Sequence[str]
) -> Path:
    """``<name>.md``: the runs (axes, cost, the analysed errors, Pareto membership) and the observed
    orders, as markdown tables — what the README quotes."""
    columns = (
        list(axis_names)
        + ["status", "wall_time_s", "cpu_time_s", "fmu_calls_total", "iterations_mean"]
        + [ERROR_COLUMNS[e] for e in errors]
        + [f"pareto_{errors[0]}"]
    )
    lines = [
        f"Study `{report.name}`; reference: {report.reference}.",
        "",
        "| run | " + " | ".join(columns) + " |",
        "|" + "---|" * (len(columns) + 1),
    ]
    for row in report.rows:
        cells = {c: row.get(c, "") for c in columns}
        if row.get("warning"):  # the guard's end-of-run warning: the full text is in the CSV and HDF5
            cells["status"] = f"{cells['status']} (warned: energy balance)"
        lines.append(f"| {row['role']} | " + " | ".join(_fmt(cells[c]) for c in columns) + " |")
    if report.orders:
        lines += [
            "",
            "| error | group | observed order (least squares) | successive orders, coarsest pair first "
            "| order in the asymptotic range |",
            "|---|---|---|---|---|",
        ]
        for error, groups in report.orders.items():
            for group, fit in groups.items():
                asymptotic = fit["asymptotic"]
                over = (
                    f"{_fmt(asymptotic['order'])} ({len(asymptotic['h'])} finest points)"
                    if asymptotic["h"]
                    else f"none: {asymptotic['why_none']}"
                )
                lines.append(
                    f"| {error} | {group or 'all'} | {_fmt(fit['order'])} | "
                    + ", ".join(f"{p:.2f}" for p in fit["local"])
                    + f" | {over} |"
                )
    if report.notes:
        lines += [""] + [f"Note: {n}" for n in report.notes]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)
