"""Accuracy of the heat-conduction and body-force effects against exact solutions (fluid package directly).

- ``heating``: the wall-heating case of docs/measurements/fluid.md (a piston moving at 0.5 into gas at
  rest, rho = p = 1, gamma = 1.4, t = 0.4): e and rho of the three particles next to the piston
  and the MLS wall pressure against the exact piston shock, with and without heat conduction;
  and Sod's L1(rho) (Toro test 1, t = 0.15) with the same settings, at 400 and 1600 particles.
- ``column``: an isothermal column at rest under a body force, g L / c_T^2 = 0.5, closed tube,
  to t = 3 (about four sound crossings): density against the exact rho0 exp(g x / c_T^2), the
  largest velocity, and the total energy with the potential; the same stratified gas without
  the body force; and a uniform gas released under g (it falls and sloshes): kinetic +
  internal energy alone, and with the potential.

Run:  .venv/bin/python benchmarks/effects/accuracy_effects.py [--part heating|column|all]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock, solve_riemann
from fluid.verification import l1_error

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "scene"))
from scene_testing import column_config, isothermal_column  # noqa: E402 - the tests' exact column

BASE = {"artificial_viscosity": {}, "mirror_particles": {}, "variable_smoothing_length": {}}
CONDUCTION = {
    "none": None,
    "alpha 0.5": {"alpha": 0.5},
    "alpha 1 (default)": {},
    "alpha 2": {"alpha": 2.0},
    "pressure signal 1 (Price 2008)": {"alpha": 0.0, "alpha_pressure": 1.0},
}
SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)


def with_conduction(params):
    return dict(BASE) if params is None else {**BASE, "heat_conduction": params}


def heating_table():
    exact = piston_shock(GasState(1.0, 0.0, 1.0), 0.5, gamma=1.4, gas_side="right")
    e_exact = exact.behind.p / (0.4 * exact.behind.rho)
    print("\n## Wall heating at a piston (0.5 into rho = p = 1, t = 0.4) and Sod's L1(rho), with heat conduction")
    print(
        "| conduction | N | e - e_exact, 3 particles at the piston | rho - rho_exact | MLS wall p error | "
        "Sod L1(rho) | Sod L1 change |"
    )
    print("|---|---|---|---|---|---|---|")
    sod_plain = {}
    for label, params in CONDUCTION.items():
        effects = with_conduction(params)
        for n in (400, 1600):
            solver = SPHSolver(
                FluidConfig(
                    regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=n, left_wall="moving", effects=effects
                )
            )
            solver.advance(0.4, left=WallPath.linear(0.0, 0.4, 0.0, 0.2, 0.5, 0.5))
            f = solver.fields()
            first = np.argsort(f["x"])[:3]
            e = ", ".join(f"{f['e'][k] / e_exact - 1:+.2%}" for k in first)
            rho = ", ".join(f"{f['rho'][k] / exact.behind.rho - 1:+.2%}" for k in first)
            wall = solver.wall_pressure("left") / exact.behind.p - 1
            sod = SPHSolver(
                FluidConfig(
                    regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
                    n_particles=n,
                    effects=effects,
                )
            )
            sod.advance(0.15)
            fs = sod.fields()
            l1 = l1_error(fs["rho"], SOD.sample(fs["x"], 0.15).rho)
            sod_plain.setdefault(n, l1)
            print(
                f"| {label} | {n} | {e} | {rho} | {wall:+.2%} | {l1:.3e} | {l1 / sod_plain[n] - 1:+.1%} |", flush=True
            )


def column_table():
    g, t_end = -0.5, 3.0
    c = np.sqrt(1.4)
    print(f"\n## Isothermal column at rest, g = {g}, c_T^2 = 1, tube [0, 1], t = {t_end}")
    print(
        "| N | mean abs(rho/exact - 1) | max | interior max (10 %..90 %) | max abs(u)/c | total + potential energy "
        "change | without body force: max abs(u)/c, max abs(rho/exact - 1) |"
    )
    print("|---|---|---|---|---|---|---|")
    for n in (100, 200, 400):
        _, k = isothermal_column(n, g)
        held = SPHSolver(column_config(n, g, {**BASE, "body_force": {"g": g}}))
        start = held.diagnostics()
        held.advance(t_end)
        f, end = held.fields(), held.diagnostics()
        rel = np.abs(f["rho"] / np.exp(-k * f["x"]) - 1)
        inner = slice(n // 10, n - n // 10)
        energy = (end["total_energy"] + end["potential_energy"]) / (
            start["total_energy"] + start["potential_energy"]
        ) - 1
        free = SPHSolver(column_config(n, g, BASE))
        free.advance(t_end)
        ff = free.fields()
        print(
            f"| {n} | {rel.mean():.2e} | {rel.max():.2e} | {rel[inner].max():.2e} | {np.abs(f['u']).max() / c:.2e} | "
            f"{energy:+.1e} | {np.abs(ff['u']).max() / c:.2f}, "
            f"{np.abs(ff['rho'] / np.exp(-k * ff['x']) - 1).max():.2f} |",
            flush=True,
        )
    solver = SPHSolver(
        FluidConfig(
            regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=400, effects={**BASE, "body_force": {"g": g}}
        )
    )
    start = solver.diagnostics()
    solver.advance(t_end)
    end = solver.diagnostics()
    with_potential = (end["total_energy"] + end["potential_energy"]) / (
        start["total_energy"] + start["potential_energy"]
    )
    print(
        f"\nUniform gas released under g = {g} (400 particles, t = {t_end}): kinetic + internal energy changes by "
        f"{end['total_energy'] / start['total_energy'] - 1:+.2e}, potential energy by "
        f"{end['potential_energy'] - start['potential_energy']:+.3e}; kinetic + internal + potential by "
        f"{with_potential - 1:+.1e} (relative), {end['steps']} steps"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", choices=("heating", "column", "all"), default="all")
    args = parser.parse_args()
    if args.part in ("heating", "all"):
        heating_table()
    if args.part in ("column", "all"):
        column_table()


if __name__ == "__main__":
    main()
