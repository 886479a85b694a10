"""Convergence tables of the planar solver (docs/measurements/planar.md) and its radial profiles.

Run:  .venv/bin/python benchmarks/fluid/planar_accuracy.py [--part sod|noh|sedov|energy|all]
          [--figures docs/figures]

- Sod's tube in a periodic channel at three spacings against the exact solution, beside the 1D
  solver at the same spacing (equal spacing);
- Noh's implosion at 50, 100, 200 particles a side: post-shock density, wall heating, shock
  radius, L1(rho) (fluid.planar.measures.noh_errors);
- Sedov's blast at 52, 104, 208 a side: peak density, shock radius, L1(rho), the particles shot
  ahead of the shock; ``sedov``: the same initial state at every resolution (the close-packed
  lattice, the blast's centre between particles, the energy deposited with the coarsest
  lattice's profile, ``SEDOV_CONVERGING``); ``sedov_example``: the initial state of PySPH's
  example at each resolution (the square lattice, a particle at the centre, the deposit's width
  2.4 spacings);
- energy of a closed channel with Sod's waves reflecting to t = 0.6 (the seed case's reflection
  at a held piston: ``planar_reflection.py``).
Figures: the radial density profiles of Noh and Sedov at each resolution against the exact one.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fluid import SPHSolver
from fluid.noh import NohSolution
from fluid.planar import PlanarSolver
from fluid.planar.measures import noh_errors, radial_profile, sedov_errors
from fluid.planar.problems import NOH_TIME, SEDOV_TIME, SOD_TIME, noh, sedov, sod_channel, sod_line
from fluid.riemann import solve_riemann
from fluid.sedov import SedovSolution
from fluid.verification import l1_error

SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)
SEDOV_SIDES = (52, 104, 208)
#: Sedov's initial state for a convergence study: the same at every resolution
SEDOV_CONVERGING = {"arrangement": "hexagonal", "centre": "between", "blast_h": 2.4 * 1.04 / SEDOV_SIDES[0]}
SEDOV_KEYS = ("peak_density_error", "shock_radius_error", "l1_rho", "particles_ahead")


def order(errors, sizes) -> str:
    """Observed orders between successive resolutions (sizes: particles per unit length)."""
    return ", ".join(
        f"{np.log(abs(a) / abs(b)) / np.log(m / n):.2f}"
        for (a, b), (n, m) in zip(zip(errors, errors[1:]), zip(sizes, sizes[1:]))
    )


def sod_table() -> None:
    print("\n## Sod in a channel periodic across (20 spacings high), t = 0.15: L1(rho)")
    print("| 1/dx | particles | planar L1(rho) | 1D L1(rho), same spacing | ratio | steps | s |")
    print("|---|---|---|---|---|---|---|")
    sizes, planar_errors = (100, 200, 400), []
    for cells in sizes:
        start = time.perf_counter()
        solver = PlanarSolver(sod_channel(cells))
        steps = solver.advance(SOD_TIME)
        seconds = time.perf_counter() - start
        f = solver.fields()
        planar = l1_error(f["rho"], SOD.sample(f["x"], SOD_TIME).rho)
        line = SPHSolver(sod_line(cells))
        line.advance(SOD_TIME)
        g = line.fields()
        reference = l1_error(g["rho"], SOD.sample(g["x"], SOD_TIME).rho)
        planar_errors.append(planar)
        print(
            f"| {cells} | {f['x'].size} | {planar:.3e} | {reference:.3e} | "
            f"{planar / reference:.3f} | {steps} | {seconds:.1f} |",
            flush=True,
        )
    print(f"observed order (planar): {order(planar_errors, sizes)}")


def blast_table(name, slug, build, measure, exact, t_end, sides, keys, figures) -> None:
    print(f"\n## {name}, t = {t_end}: the problem's scheme (fluid.planar.problems)")
    print("| per side | particles | " + " | ".join(keys) + " | energy change | steps | s |")
    print("|---|---|" + "---|" * len(keys) + "---|---|---|")
    rows, profiles = [], []
    for side in sides:
        config, particles = build(side)
        start = time.perf_counter()
        solver = PlanarSolver(config, particles)
        energy = solver.diagnostics()["total_energy"]
        steps = solver.advance(t_end)
        seconds = time.perf_counter() - start
        energy = solver.diagnostics()["total_energy"] / energy - 1.0
        f = solver.fields()
        errors = measure(f["x"], f["y"], f["rho"], t_end, exact, config.spacing)
        rows.append(errors)
        r = np.hypot(f["x"], f["y"])
        profiles.append((side, *radial_profile(r, f["rho"], config.spacing, 2.0 * exact.shock_radius(t_end))))
        cells = " | ".join(f"{errors[k]:+.2%}" if k.endswith("error") else f"{errors[k]:.4g}" for k in keys)
        print(f"| {side} | {f['x'].size} | {cells} | {energy:+.1e} | {steps} | {seconds:.1f} |", flush=True)
    for k in keys:
        if k.endswith("error") or k == "l1_rho":
            print(f"observed order of {k}: {order([r[k] for r in rows], sides)}")
    if figures:
        plot_profiles(name, slug, profiles, exact, t_end, figures)


def plot_profiles(name, slug, profiles, exact, t_end, folder) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    r = np.linspace(1e-4, 2.0 * exact.shock_radius(t_end), 800)
    ax.plot(r, exact.sample(r, t_end).rho, "k-", lw=1.2, label="exact")
    for side, centres, medians in profiles:
        ax.plot(centres, medians, "-", lw=1, label=f"{side} x {side} (median per radial bin)")
    ax.set_xlabel("r [m]")
    ax.set_ylabel("density [kg/m3]")
    ax.set_title(f"{name}, t = {t_end}")
    ax.grid(alpha=0.3)
    ax.legend()
    path = Path(folder) / f"planar_{slug}_profiles.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"figure: {path}")


def energy_table() -> None:
    print("\n## Closed channel (Sod, walls at both ends, periodic across) to t = 0.6: energy")
    print("| 1/dx | steps | relative change of total energy | mass change |")
    print("|---|---|---|---|")
    for cells in (100, 200):
        solver = PlanarSolver(sod_channel(cells))
        start = solver.diagnostics()
        steps = solver.advance(0.6)
        end = solver.diagnostics()
        print(
            f"| {cells} | {steps} | {end['total_energy'] / start['total_energy'] - 1:+.2e} | "
            f"{end['mass'] - start['mass']:.1e} |",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", default="all", choices=("sod", "noh", "sedov", "sedov_example", "energy", "all"))
    parser.add_argument("--figures", default="", help="folder for the profile figures")
    args = parser.parse_args()
    if args.part in ("sod", "all"):
        sod_table()
    if args.part in ("noh", "all"):
        blast_table(
            "Noh's implosion",
            "noh",
            noh,
            noh_errors,
            NohSolution(),
            NOH_TIME,
            (50, 100, 200),
            ("post_shock_error", "wall_heating_error", "shock_radius_error", "l1_rho"),
            args.figures,
        )
    if args.part in ("sedov", "all"):
        blast_table(
            "Sedov's blast, the same initial state at every resolution",
            "sedov",
            lambda side: sedov(side, **SEDOV_CONVERGING),
            sedov_errors,
            SedovSolution(5.0 / 3.0),
            SEDOV_TIME,
            SEDOV_SIDES,
            SEDOV_KEYS,
            args.figures,
        )
    if args.part in ("sedov_example", "all"):
        blast_table(
            "Sedov's blast, PySPH's example's initial state at each resolution",
            "sedov_example",
            sedov,
            sedov_errors,
            SedovSolution(5.0 / 3.0),
            SEDOV_TIME,
            SEDOV_SIDES,
            SEDOV_KEYS,
            args.figures,
        )
    if args.part in ("energy", "all"):
        energy_table()


if __name__ == "__main__":
    main()
