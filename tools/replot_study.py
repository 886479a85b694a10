"""Redraw a study's figures and order table from the table it wrote, without its results files.

``cosim study`` writes ``<name>.csv`` (every run's axes, costs and errors) next to its figures; the
run cache holding the results files may be gone (another machine, a fresh clone). This reads the
CSV back, matches its rows to the study file's runs by their titles, analyses them again
(:func:`cosim.study.report.analyse_rows`: Pareto flags, cost column, observed orders) and writes
``<name>_orders.csv`` and the PNGs into the output folder. The measured numbers are the CSV's.

Usage::

    python tools/replot_study.py studies/coupling_over_H.yaml docs/figures/coupling_over_H.csv docs/figures
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path


def _value(text: str):
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def replot(study_file, table, out_dir) -> list[Path]:
    from cosim.study import load_study
    from cosim.study.output import write_orders_csv
    from cosim.study.plots import plot_study
    from cosim.study.report import analyse_rows, reference_text

    study = load_study(study_file, fmu_identity=lambda scenario: {})
    with open(table, newline="") as f:
        by_title = {(row["role"], row["run"]): {k: _value(v) for k, v in row.items()} for row in csv.DictReader(f)}
    compared = study.runs + ([study.reference_run] if study.reference_run else [])
    missing = [run.title for run in compared if (run.role, run.title) not in by_title]
    if missing:
        raise SystemExit(f"{table}: no row for the run(s) {', '.join(missing)} of {study_file}")
    rows = [by_title[(run.role, run.title)] for run in compared]
    report = analyse_rows(study, compared, rows, reference_text(study))
    out_dir = Path(out_dir)
    return [write_orders_csv(report, out_dir / f"{study.name}_orders.csv")] + plot_study(study, report, out_dir)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study", help="the study file")
    parser.add_argument("table", help="the <name>.csv it wrote")
    parser.add_argument("out_dir", help="where the figures and the order table go")
    args = parser.parse_args(argv)
    for path in replot(args.study, args.table, args.out_dir):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
