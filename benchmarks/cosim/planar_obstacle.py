"""A shock passing an obstacle before the piston (``scenarios/shock_obstacle_2d.yaml``): the piston
history at several resolutions against the finest run.

Run:  .venv/bin/python benchmarks/cosim/planar_obstacle.py [--folder results/planar_obstacle]
          [--planar 50 100 200] [--end-time 0.006]

Runs (or reuses, when its complete file is in ``--folder``) the scenario at each ``--planar``
number of particles along the tube (the last, the finest, is the reference), the same channel
without the block at the finest resolution, and the 1D seed run ``scenarios/seed_piston.yaml``:
what the block changes. Prints, for each run, the largest piston excursion, the largest
difference of its displacement history from the finest run's and from the next finer run (its own
resolution error), relative to the finest run's largest excursion, and the energy balance's
largest error over the gas's gross work on the piston.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from piston_runs import history

SCENE = "scenarios/shock_obstacle_2d.yaml"
LINE = "scenarios/seed_piston.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default="results/planar_obstacle")
    parser.add_argument("--planar", type=int, nargs="+", default=[50, 100, 200])
    parser.add_argument("--end-time", type=float, default=0.006)
    args = parser.parse_args()
    folder = Path(args.folder)
    folder.mkdir(parents=True, exist_ok=True)
    common = {"end_time": args.end_time, "output.snapshot_times": []}
    finest = args.planar[-1]
    runs = [
        (f"obstacle_{n}", SCENE, {**common, "fluid.n_particles": n}, f"2D with the block, {n} along x")
        for n in args.planar
    ]
    runs += [
        (
            f"no_obstacle_{finest}",
            SCENE,
            {**common, "fluid.n_particles": finest, "fluid.obstacles": []},
            f"2D without the block, {finest} along x",
        ),
        ("line_seed", LINE, common, "1D seed run (500, equal mass)"),
    ]
    histories = {name: history(folder, name, scenario, overrides) for name, scenario, overrides, _ in runs}
    t_ref, reference, *_ = histories[f"obstacle_{finest}"]
    scale = np.abs(reference).max()
    print(
        f"piston displacement q(t) to t = {args.end_time} s; differences: max over t of |q - q_ref| / "
        f"max |q_finest| (max |q_finest| = {scale:.5f} m, {finest} along x)"
    )
    print("| run | spacing [mm] | max abs(q) [m] | vs the finest | vs the next finer | energy balance | run |")
    print("|---|---|---|---|---|---|---|")
    for index, (name, _, overrides, label) in enumerate(runs):
        t, q, origin, balance = histories[name]
        if t.shape != t_ref.shape or np.abs(t - t_ref).max() > 1e-12:
            raise SystemExit(f"{name}: its recorded times differ from the finest run's")
        n = overrides.get("fluid.n_particles")
        spacing = f"{1000.0 / n:.1f}" if n else "equal mass"
        finer = runs[index + 1][0] if name.startswith("obstacle") and n != finest else None
        step = f"{np.abs(q - histories[finer][1]).max() / scale:.2%}" if finer else "-"
        print(
            f"| {label} | {spacing} | {np.abs(q).max():.5f} | {np.abs(q - reference).max() / scale:.2%} | "
            f"{step} | {balance:.1e} | {origin} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
