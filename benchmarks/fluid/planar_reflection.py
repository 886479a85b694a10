"""The seed case's reflected shock at a held piston in the plane, and why a planar gas squeezed
or stretched along x only carries less pressure across x than its own (docs/measurements/planar.md).

Run:  .venv/bin/python benchmarks/fluid/planar_reflection.py [--part bias|reflection|all]
          [--h-factors 1.3 1.5]

- ``bias``: a square lattice at rest stretched along x by the density ratio r (the spacing along x
  dx / r, h = h0 (rho0/rho)^(1/2) by (24)): the pressure its pairs carry across a plane normal to x
  (the push of a wall's mirrors, whose pairs are the pairs across that plane, over the wall's
  length) over the pressure of its nominal state, (gamma - 1) rho_nominal e: beta = (B/L)
  (rho_SPH / rho_nominal), B the push of a unit pressure, L the wall's length, and the summation
  density over the nominal one (what the pressure of the gas itself reads);
- ``reflection``: the seed case in a channel 24 spacings high (periodic across), the piston held:
  the piston pressure, mean over 1.1-1.3 ms, against the exact reflected shock, by each wall-load
  estimate, beside the planar gas within 5 cm of the piston and the 1D solver at the same spacing
  and h.
"""

from __future__ import annotations

import argparse

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.planar import PLANAR_WALL_PRESSURES, GasBlock, PlanarConfig, PlanarSolver, PlanarWall
from fluid.planar.problems import end_walls
from fluid.riemann import GasState, reflected_shock, solve_riemann

SEED_REGIONS = ((0.0, 0.5, 1.0, 1e5), (0.5, 1.0, 10.0, 1e6))
#: the seed case's states stretched along x: the rarefied gas behind the piston (0.3), the dense
#: gas's star state (0.39), the light gas behind the shock (2.04) and behind its reflection (3.81)
RATIOS = (0.3, 0.39, 0.6, 1.0, 2.04, 3.81)


def pressure_across(ratio: float, h_factor: float, spacing: float = 0.01, rows: int = 32) -> tuple[float, float]:
    """``(beta, rho_SPH / rho_nominal)`` of a lattice at rest stretched by ``ratio`` along x
    (module docstring)."""
    along = spacing / ratio
    columns = int(round(1.5 / along))
    gx, gy = np.meshgrid((np.arange(columns) + 0.5) * along, (np.arange(rows) + 0.5) * spacing, indexing="ij")
    n, rho, p = gx.size, ratio, 1e5
    particles = {
        "x": gx.ravel(),
        "y": gy.ravel(),
        "u": np.zeros(n),
        "v": np.zeros(n),
        "rho": np.full(n, rho),
        "e": np.full(n, p / (0.4 * rho)),
        "m": np.full(n, spacing * spacing),
        "h": np.full(n, h_factor * spacing / np.sqrt(ratio)),
    }
    walls = (PlanarWall("left", (0.0, 0.0), (1.0, 0.0)), PlanarWall("right", (columns * along, 0.0), (-1.0, 0.0)))
    config = PlanarConfig(
        blocks=(),
        spacing=spacing,
        h_factor=h_factor,
        walls=walls,
        periodic={"y": (0.0, rows * spacing)},
        wall_pressure="wall_force",  # at rest: the mirrors' pressure push, the pairs across x = 0
    )
    solver = PlanarSolver(config, particles)
    rho_sph = solver.fields()["rho"]
    middle = np.abs(solver.fields()["x"] - 0.75) < 0.1
    return solver.wall_pressure("left") / p, float(np.mean(rho_sph[middle]) / rho)


def bias_table(h_factors) -> None:
    print(
        "\n## A lattice at rest stretched along x by r: beta, the pressure carried across x over its "
        "nominal pressure (and its summation density over the nominal one)"
    )
    print("| h / dx | " + " | ".join(f"r = {r}" for r in RATIOS) + " |")
    print("|---|" + "---|" * len(RATIOS))
    for h_factor in h_factors:
        cells = [pressure_across(r, h_factor) for r in RATIOS]
        print(f"| {h_factor} | " + " | ".join(f"{b:.4f} ({d:.4f})" for b, d in cells) + " |", flush=True)


def reflection_table(h_factors) -> None:
    print(
        "\n## The seed case's reflection at a held piston (channel 24 spacings high, periodic across): "
        "piston pressure, mean over 1.1-1.3 ms, against the exact reflected shock"
    )
    loads = tuple(PLANAR_WALL_PRESSURES)
    columns = [f"planar, {name}" for name in loads] + ["planar gas within 5 cm", "1D, same spacing and h"]
    print("| h / dx | 1/dx | " + " | ".join(columns) + " |")
    print("|---|---|" + "---|" * (len(loads) + 2))
    star = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), gamma=1.4)
    exact = reflected_shock(
        GasState(1.0, 0.0, 1e5), GasState(star.rho_star_left, star.u_star, star.p_star), gamma=1.4
    ).behind.p
    for h_factor in h_factors:
        for cells in (50, 100, 200):
            dx = 1.0 / cells
            height = 24 * dx
            blocks = tuple(GasBlock(a, b, 0.0, height, rho, p) for a, b, rho, p in SEED_REGIONS)
            planar = {
                name: PlanarSolver(
                    PlanarConfig(
                        blocks=blocks,
                        spacing=dx,
                        h_factor=h_factor,
                        periodic={"y": (0.0, height)},
                        walls=end_walls(0.0, 1.0, moving_left=True),
                        wall_pressure=name,
                    )
                )
                for name in loads
            }
            line = SPHSolver(
                FluidConfig(
                    regions=tuple(GasRegion(a, b, rho, 0.0, p) for a, b, rho, p in SEED_REGIONS),
                    n_particles=cells,
                    spacing="equal_spacing",
                    h_factor=h_factor,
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
            print(f"| {h_factor} | {cells} | " + " | ".join(f"{v:+.2%}" for v in mean) + " |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", default="all", choices=("bias", "reflection", "all"))
    parser.add_argument("--h-factors", type=float, nargs="+", default=[1.3, 1.5])
    args = parser.parse_args()
    if args.part in ("bias", "all"):
        bias_table(args.h_factors)
    if args.part in ("reflection", "all"):
        reflection_table(args.h_factors)


if __name__ == "__main__":
    main()
