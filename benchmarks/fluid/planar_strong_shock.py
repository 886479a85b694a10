"""The hard cases' strong shock in a channel, the planar solver alone, both walls fixed: how the
squeezed lattice loses its planarity (docs/measurements/hard.md, "The 2D rows").

Run:  .venv/bin/python benchmarks/fluid/planar_strong_shock.py [--rows 16] [--h-factor 1.3]
          [--min-ratio 0] [--b 1] [--courant 1] [--end 1.2e-3]

Toro's test-3-type tube of ``scenarios/hard/strong_shock.yaml`` (rho = 1 on both sides, p = 1e2 |
1e6 Pa, gamma = 1.4, 300 spacings along [0, 1] m), periodic across ``--rows`` spacings, SSP-RK3
at Courant ``--courant``, Monaghan's viscosity a = 1 and ``--b``, (24) with ``--min-ratio``.  Prints, at each
time, the largest transverse speed |v|, where it is, the least h over the spacing, and the load on
the wall the shock reflects from; or how the run stopped.
"""

from __future__ import annotations

import argparse

import numpy as np

from fluid import SimulationError
from fluid.planar import GasBlock, PlanarConfig, PlanarSolver
from fluid.planar.problems import end_walls

TIMES = (1e-4, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4, 6.5e-4, 7e-4, 8e-4, 1e-3, 1.2e-3)


def channel(cells: int, rows: int, h_factor: float, min_ratio: float, b: float, courant: float) -> PlanarConfig:
    dx = 1.0 / cells
    height = rows * dx
    return PlanarConfig(
        blocks=(GasBlock(0.0, 0.5, 0.0, height, 1.0, 1e2), GasBlock(0.5, 1.0, 0.0, height, 1.0, 1e6)),
        spacing=dx,
        walls=end_walls(0.0, 1.0),
        periodic={"y": (0.0, height)},
        gamma=1.4,
        integrator="ssp_rk3",
        courant=courant,
        h_factor=h_factor,
        effects={
            "artificial_viscosity": {"a": 1.0, "b": b},
            "mirror_particles": {},
            "variable_smoothing_length": {"min_ratio": min_ratio},
        },
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=300)
    parser.add_argument("--rows", type=int, default=16)
    parser.add_argument("--h-factor", type=float, default=1.3)
    parser.add_argument("--min-ratio", type=float, default=0.0)
    parser.add_argument("--b", type=float, default=1.0)
    parser.add_argument("--courant", type=float, default=1.0)
    parser.add_argument("--end", type=float, default=1.2e-3)
    args = parser.parse_args()
    solver = PlanarSolver(channel(args.cells, args.rows, args.h_factor, args.min_ratio, args.b, args.courant))
    energy = solver.diagnostics()["total_energy"]
    print("| t [ms] | max abs(v) [m/s] | at x [m] | its rho | least h / dx | wall pressure [Pa] | energy change |")
    print("|---|---|---|---|---|---|---|")
    for t in (t for t in TIMES if t <= args.end + 1e-15):
        try:
            solver.advance(t)
        except SimulationError as exc:
            print(f"stopped: {str(exc)[:240]}")
            return
        f = solver.fields()
        k = int(np.argmax(np.abs(f["v"])))
        print(
            f"| {t * 1e3:.2f} | {abs(f['v'][k]):.3g} | {f['x'][k]:.4f} | {f['rho'][k]:.3g} | "
            f"{f['h'].min() * args.cells:.3f} | {solver.wall_pressure('left'):.4g} | "
            f"{solver.diagnostics()['total_energy'] / energy - 1.0:+.1e} |",
            flush=True,
        )
    print("finished")


if __name__ == "__main__":
    main()
