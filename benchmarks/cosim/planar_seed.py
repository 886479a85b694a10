"""The seed scene in 2D against the 1D seed run: piston histories at several resolutions.

Run:  .venv/bin/python benchmarks/cosim/planar_seed.py [--folder results/planar_seed]
          [--planar 50 100 200] [--line 50 100 200 400 1000] [--end-time 0.03]
          [--planar-wall-pressure ghost_mean_pressure] [--planar-set fluid.h_factor=1.8 ...]

Runs (or reuses, when its file is in ``--folder``) ``scenarios/seed_piston_2d.yaml`` at each
``--planar`` number of particles along the tube, the 1D seed run ``scenarios/seed_piston.yaml``
(500 particles, equal mass), the same 1D scene at equal spacing for each ``--line`` number (the
planar gas's spacing rule, so the 1D solver's own resolution error at each spacing) and at 2000
equal-mass particles (the finest reference). Prints, for each run, the largest piston excursion
and the largest difference of its displacement history from the 1D seed run's, from the finest
run's and from the next finer run of its kind (2D or 1D at equal spacing: its own resolution
error), relative to the seed run's largest excursion, and the energy balance's largest error over
the gas's gross work on the piston.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml
from piston_runs import history

PLANAR = "scenarios/seed_piston_2d.yaml"
LINE = "scenarios/seed_piston.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/planar_seed")
    parser.add_argument("--planar", type=int, nargs="*", default=[50, 100, 200])
    parser.add_argument("--line", type=int, nargs="*", default=[50, 100, 200, 400, 1000])
    parser.add_argument("--end-time", type=float, default=0.03)
    parser.add_argument(
        "--planar-wall-pressure",
        default=None,
        help="the planar fluid's wall-load estimate (fluid.planar.PLANAR_WALL_PRESSURES); "
        "its runs are named planar_<estimate>_<n>",
    )
    parser.add_argument(
        "--planar-set",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="scenario overrides of the planar runs (YAML values); their runs are named planar_<key>_<value>_<n>",
    )
    args = parser.parse_args()
    folder = Path(args.folder)
    folder.mkdir(parents=True, exist_ok=True)
    common = {"end_time": args.end_time}
    line = {**common, "output.snapshot_times": []}
    runs = [
        ("line_seed", LINE, line, "1D seed run (500, equal mass)"),
        ("line_seed2000", LINE, {**line, "fluid.n_particles": 2000}, "1D, 2000 equal mass (finest)"),
    ]
    runs += [
        (
            f"line_{n}",
            LINE,
            {**line, "fluid.n_particles": n, "fluid.spacing": "equal_spacing"},
            f"1D, {n} equal spacing",
        )
        for n in args.line
    ]
    estimate = args.planar_wall_pressure
    settings = dict(setting.split("=", 1) for setting in args.planar_set)
    tags = ([estimate] if estimate else []) + [f"{key.split('.')[-1]}_{value}" for key, value in settings.items()]
    prefix = "_".join(["planar"] + tags)
    planar = {key: yaml.safe_load(value) for key, value in settings.items()}
    runs += [
        (
            f"{prefix}_{n}",
            PLANAR,
            {**common, **planar, "fluid.n_particles": n},
            f"2D, {n} along x{''.join(f', {tag}' for tag in tags)}",
        )
        for n in args.planar
    ]
    histories = {
        name: history(folder, name, scenario, overrides, estimate if name.startswith("planar") else None)
        for name, scenario, overrides, _ in runs
    }
    t_ref, seed, *_ = histories["line_seed"]
    finest = histories["line_seed2000"][1]
    scale = np.abs(seed).max()
    print(
        f"piston displacement q(t) to t = {args.end_time} s; differences: max over t of |q - q_ref| / "
        f"max |q_seed| (max |q_seed| = {scale:.5f} m)"
    )
    print(
        "| run | spacing [mm] | max abs(q) [m] | vs 1D seed run | vs 1D finest | vs the next finer of its kind "
        "| energy balance | run |"
    )
    print("|---|---|---|---|---|---|---|---|")
    kinds = {name: name.split("_")[0] for name, *_ in runs if name[-1].isdigit() and "seed" not in name}
    for index, (name, _, overrides, label) in enumerate(runs):
        t, q, origin, balance = histories[name]
        if t.shape != t_ref.shape or np.abs(t - t_ref).max() > 1e-12:
            raise SystemExit(f"{name}: its recorded times differ from the seed run's")
        equal_spacing = name.startswith("planar") or overrides.get("fluid.spacing") == "equal_spacing"
        spacing = f"{1000.0 / overrides['fluid.n_particles']:.1f}" if equal_spacing else "equal mass"
        finer = next(
            (other for other, *_ in runs[index + 1 :] if name in kinds and kinds.get(other) == kinds[name]), None
        )
        step = f"{np.abs(q - histories[finer][1]).max() / scale:.2%}" if finer else "-"
        print(
            f"| {label} | {spacing} | {np.abs(q).max():.5f} | {np.abs(q - seed).max() / scale:.2%} | "
            f"{np.abs(q - finest).max() / scale:.2%} | {step} | {balance:.1e} | {origin} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
