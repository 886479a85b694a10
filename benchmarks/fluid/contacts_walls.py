"""Accuracy at contacts and walls: Toro's test 3 contact and Sod's shock reflected from a wall.

Run:  .venv/bin/python benchmarks/fluid/contacts_walls.py [--part contact|reflection|all]

contact: Toro (2009) test 3 (rho = 1 both sides, p = 1000 | 0.01, [0, 1], membrane at 0.5,
t = 0.012, equal-mass particles = equal spacing), 200 ... 1600 particles: L1 of rho, p/p*,
u/u*, the pressure blip (the largest and smallest p/p* - 1 in the star region, more than 4 h from
the rarefaction's tail and the shock), steps and CPU time, for the defaults and each treatment;
and the states of the particles next to the contact (the cause).

reflection: Sod with rigid walls; the shock reaches the right wall at t_w = 0.285 and its
reflection runs back at 1.01: its position (the mid-level between the two densities, from the
wall) against the exact one at t_w + 0.1, the plateau behind the incident shock at t = 0.25
against the exact state (velocity, density), Sod's L1(rho) at t = 0.15 and its CPU time, 400 ...
3200 particles, for the Gaussian truncated at 3h (default) and at 3.5h.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver
from fluid.riemann import GasState, reflected_shock, solve_riemann
from fluid.verification import front_position, l1_error

TORO3 = ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 0.012)
CORE = {"artificial_viscosity": {}, "mirror_particles": {}, "variable_smoothing_length": {}}
CONTACT_VARIANTS = {
    "defaults (no conduction)": {},
    "heat_conduction alpha = 1 (compression signal)": {"effects": {**CORE, "heat_conduction": {"alpha": 1.0}}},
    "heat_conduction alpha_pressure = 0.1 (Price)": {
        "effects": {**CORE, "heat_conduction": {"alpha": 0.0, "alpha_pressure": 0.1}}
    },
    "heat_conduction alpha_pressure = 0.5 (Price)": {
        "effects": {**CORE, "heat_conduction": {"alpha": 0.0, "alpha_pressure": 0.5}}
    },
    "heat_conduction alpha_pressure = 1 (Price)": {
        "effects": {**CORE, "heat_conduction": {"alpha": 0.0, "alpha_pressure": 1.0}}
    },
    "wide_gaussian kernel": {"kernel": "wide_gaussian"},
}
SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)


def toro3(n: int, **overrides) -> tuple:
    left, right, t_end = TORO3
    solver = SPHSolver(
        FluidConfig(regions=(GasRegion(0.0, 0.5, *left), GasRegion(0.5, 1.0, *right)), n_particles=n, **overrides)
    )
    cpu = time.process_time()
    solver.advance(t_end)
    return solver, time.process_time() - cpu


def contact_table() -> None:
    left, right, t_end = TORO3
    exact = solve_riemann(left, right, gamma=1.4)
    waves = exact.wave_positions(t_end, 0.5)
    print("\n## Toro test 3 at t = 0.012: the contact's pressure blip and the L1 errors")
    print(
        f"exact: p* = {exact.p_star:.6g}, u* = {exact.u_star:.6g}, rho* = "
        f"{exact.rho_star_left:.5g} | {exact.rho_star_right:.5g}"
    )
    print("| treatment | N | L1(rho) | L1(p)/p* | L1(u)/u* | blip max, min of p/p* - 1 | steps | CPU s |")
    print("|---|---|---|---|---|---|---|---|")
    for label, overrides in CONTACT_VARIANTS.items():
        for n in (200, 400, 800, 1600):
            solver, cpu = toro3(n, **overrides)
            f = solver.fields()
            sample = exact.sample(f["x"], t_end, x0=0.5)
            h = float(np.median(f["h"]))
            star = (f["x"] > waves["left_tail"] + 4 * h) & (f["x"] < waves["right_head"] - 4 * h)
            blip = f["p"][star] / exact.p_star - 1.0
            print(
                f"| {label} | {n} | {l1_error(f['rho'], sample.rho):.3e} | "
                f"{l1_error(f['p'], sample.p) / exact.p_star:.3e} | "
                f"{l1_error(f['u'], sample.u) / exact.u_star:.3e} | {blip.max():+.1%}, "
                f"{blip.min():+.1%} | {solver.steps} | {cpu:.3f} |",
                flush=True,
            )
    solver, _ = toro3(400)
    f = solver.fields()
    near = np.argsort(np.abs(f["x"] - waves["contact"]))[:6]
    e_exact = {"hot": exact.p_star / (0.4 * exact.rho_star_left), "cold": exact.p_star / (0.4 * exact.rho_star_right)}
    print("\nThe six particles nearest the contact, 400 particles (defaults): x, rho, e / e_exact of its side, p/p*")
    for k in sorted(near, key=lambda k: f["x"][k]):
        side = "hot" if f["x"][k] < waves["contact"] else "cold"
        rho_side = exact.rho_star_left if side == "hot" else exact.rho_star_right
        print(
            f"- {side}: x = {f['x'][k]:.5f}, rho = {f['rho'][k]:.4f} ({f['rho'][k] / rho_side - 1:+.0%}),"
            f" e {f['e'][k] / e_exact[side] - 1:+.0%}, p/p* = {f['p'][k] / exact.p_star:.3f}"
        )


def sod_tube(n: int, **overrides) -> SPHSolver:
    return SPHSolver(
        FluidConfig(
            regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
            n_particles=n,
            **overrides,
        )
    )


def reflection_table() -> None:
    shock_speed = SOD.wave_speeds()["right_head"]
    t_wall = 0.5 / shock_speed
    post = GasState(SOD.rho_star_right, SOD.u_star, SOD.p_star)
    reflected = reflected_shock(GasState(0.125, 0.0, 0.1), post)
    level = 0.5 * (post.rho + reflected.behind.rho)
    t_watch = t_wall + 0.1
    print(
        f"\n## Sod's shock reflected from the right wall: it arrives at t_w = {t_wall:.4f}, the "
        f"reflection runs back at {-reflected.speed:.4f}; position at t_w + 0.1 = {t_watch:.4f}"
    )
    print(
        "| kernel | N | plateau u / u* - 1 at t = 0.25 | plateau rho / rho* - 1 | incident shock "
        "offset at 0.25, mm | reflected shock lag at t_w + 0.1, mm (dx) | Sod L1(rho) at 0.15 | "
        "CPU s to 0.15 |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for kernel in ("gaussian", "wide_gaussian"):
        for n in (400, 800, 1600, 3200):
            solver = sod_tube(n, kernel=kernel)
            cpu = time.process_time()
            solver.advance(0.15)
            cpu = time.process_time() - cpu
            f = solver.fields()
            l1 = l1_error(f["rho"], SOD.sample(f["x"], 0.15).rho)
            solver.advance(0.25)
            f = solver.fields()
            incident = front_position(f["x"], f["rho"], 0.5 * (0.125 + post.rho), "right_to_left")
            plateau = (f["x"] > SOD.u_star * 0.25 + 0.03) & (f["x"] < incident - 0.03)
            du = np.median(f["u"][plateau]) / SOD.u_star - 1.0
            drho = np.median(f["rho"][plateau]) / SOD.rho_star_right - 1.0
            solver.advance(t_watch)
            f = solver.fields()
            x_shock = front_position(f["x"], f["rho"], level, "right_to_left")
            lag = x_shock - (0.5 + reflected.speed * (t_watch - t_wall))
            dx = float(np.median(np.diff(np.sort(f["x"][f["x"] > x_shock]))))
            print(
                f"| {kernel} | {n} | {du:+.2e} | {drho:+.2e} | "
                f"{(incident - shock_speed * 0.25) * 1e3:+.3f} | {lag * 1e3:+.3f} ({lag / dx:+.2f}) | "
                f"{l1:.3e} | {cpu:.3f} |",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=("contact", "reflection", "all"), default="all")
    args = parser.parse_args()
    sod_tube(50).advance(0.01)  # load the kernels
    if args.part in ("contact", "all"):
        contact_table()
    if args.part in ("reflection", "all"):
        reflection_table()


if __name__ == "__main__":
    main()
