"""Convergence tables of the planar solver (docs/measurements/planar.md) and its radial profiles.

Run:  .venv/bin/python benchmarks/fluid/planar_accuracy.py [--part sod|noh|sedov|energy|reflection|all]
          [--figures docs/figures]

- Sod's tube in a periodic channel at three spacings against the exact solution, beside the 1D
  solver at the same spacing (equal spacing);
- Noh's implosion at 50, 100, 200 particles a side: post-shock density, wall heating, shock
  radius, L1(rho) (fluid.planar.measures.noh_errors);
- Sedov's blast at 52, 104, 208 a side: peak density, shock radius, L1(rho);
- energy of a closed channel with Sod's waves reflecting to t = 0.6;
- the seed case's reflected shock at a held piston: the piston pressure against the exact one.
Figures: the radial density profiles of Noh and Sedov at each resolution against the exact one.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.noh import NohSolution
from fluid.planar import PLANAR_WALL_PRESSURES, GasBlock, PlanarConfig, PlanarSolver
from fluid.planar.measures import noh_errors, radial_profile, sedov_errors
from fluid.planar.problems import NOH_TIME, SEDOV_TIME, SOD_TIME, end_walls, noh, sedov, sod_channel, sod_line
from fluid.riemann import GasState, reflected_shock, solve_riemann
from fluid.sedov import SedovSolution
from fluid.verification import l1_error

SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)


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


def reflection_table() -> None:
    print(
        "\n## The seed case's reflection at a held piston (channel 16 spacings high, periodic across): "
        "piston pressure, mean over 1.1-1.3 ms, against the exact reflected shock"
    )
    loads = tuple(PLANAR_WALL_PRESSURES)
    columns = [f"planar, {name}" for name in loads] + ["planar gas within 5 cm", "1D, same spacing"]
    print("| 1/dx | " + " | ".join(columns) + " |")
    print("|---|" + "---|" * (len(loads) + 2))
    star = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), gamma=1.4)
    exact = reflected_shock(
        GasState(1.0, 0.0, 1e5), GasState(star.rho_star_left, star.u_star, star.p_star), gamma=1.4
    ).behind.p
    for cells in (50, 100, 200):
        dx, regions = 1.0 / cells, ((0.0, 0.5, 1.0, 1e5), (0.5, 1.0, 10.0, 1e6))
        height = 16 * dx
        blocks = tuple(GasBlock(a, b, 0.0, height, rho, p) for a, b, rho, p in regions)
        planar = {
            name: PlanarSolver(
                PlanarConfig(
                    blocks=blocks,
                    spacing=dx,
                    periodic={"y": (0.0, height)},
                    walls=end_walls(0.0, 1.0, moving_left=True),
                    wall_pressure=name,
                )
            )
            for name in loads
        }
        line = SPHSolver(
            FluidConfig(
                regions=tuple(GasRegion(a, b, rho, 0.0, p) for a, b, rho, p in regions),
                n_particles=cells,
                spacing="equal_spacing",
                left_wall="moving",
            )
        )
        late = []
        for k in range(1, 131):
            t = k * 1e-5
            for solver in planar.values():
                solver.advance(t, walls={"left": WallPath.at_rest(solver.t, t, 0.0)})
            line.advance(t, left=WallPath.at_rest(line.t, t, 0.0))
            if k > 110:
                f = planar[loads[0]].fields()
                gas = f["p"][f["x"] < 0.05].mean()
                late.append([s.wall_pressure("left") for s in planar.values()] + [gas, line.wall_pressure("left")])
        mean = np.mean(late, axis=0) / exact - 1.0
        print(f"| {cells} | " + " | ".join(f"{v:+.2%}" for v in mean) + " |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", default="all", choices=("sod", "noh", "sedov", "energy", "reflection", "all"))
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
            "Sedov's blast",
            "sedov",
            sedov,
            sedov_errors,
            SedovSolution(5.0 / 3.0),
            SEDOV_TIME,
            (52, 104, 208),
            ("peak_density_error", "shock_radius_error", "l1_rho"),
            args.figures,
        )
    if args.part in ("energy", "all"):
        energy_table()
    if args.part in ("reflection", "all"):
        reflection_table()


if __name__ == "__main__":
    main()
