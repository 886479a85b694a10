"""Accuracy tables of docs/measurements/fluid.md: Fig. 7 (500...4000 particles), Sod convergence and
variants, the time-step study (integrator x Courant factor), wall heating at a moving piston.

Run:  .venv/bin/python benchmarks/fluid/accuracy_tables.py [--part fig7|sod|step|wall|energy]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock, solve_riemann
from fluid.verification import front_position, l1_error, plateau_value

T_FIG7 = 0.743e-3
FIG7 = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), gamma=1.4)
SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)


def fig7_table() -> None:
    print("\n## Fig. 7 (1 m tube, membrane at 0.5 m, t = 0.743 ms), default configuration")
    print(
        f"exact: p* = {FIG7.p_star:.5g} Pa, u* = {FIG7.u_star:.5g} m/s, shock at "
        f"{FIG7.wave_positions(T_FIG7, 0.5)['left_head']:.5f} m"
    )
    print("| N | L1(rho) kg/m3 | L1(u) m/s | L1(p) Pa | p* error | shock error / dx | steps | s |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (500, 1000, 2000, 4000):
        config = FluidConfig(
            regions=(GasRegion(0.0, 0.5, 1.0, 0.0, 1e5), GasRegion(0.5, 1.0, 10.0, 0.0, 1e6)), n_particles=n
        )
        start = time.perf_counter()
        solver = SPHSolver(config)
        steps = solver.advance(T_FIG7)
        seconds = time.perf_counter() - start
        f = solver.fields()
        exact = FIG7.sample(f["x"], T_FIG7, x0=0.5)
        waves = FIG7.wave_positions(T_FIG7, 0.5)
        shock = front_position(f["x"], f["rho"], 0.5 * (1.0 + FIG7.rho_star_left), "left_to_right")
        p_star = plateau_value(f["x"], f["p"], shock + 0.02, waves["right_tail"] - 0.02)
        dx = 0.5 / np.sum(f["x"] < 0.5)
        print(
            f"| {n} | {l1_error(f['rho'], exact.rho):.3e} | {l1_error(f['u'], exact.u):.3g} | "
            f"{l1_error(f['p'], exact.p):.3g} | {p_star / FIG7.p_star - 1:+.2%} | "
            f"{(shock - waves['left_head']) / dx:+.2f} | {steps} | {seconds:.2f} |",
            flush=True,
        )


def sod_l1(n, **overrides):
    config = FluidConfig(
        regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=n, **overrides
    )
    solver = SPHSolver(config)
    solver.advance(0.15)
    f = solver.fields()
    return l1_error(f["rho"], SOD.sample(f["x"], 0.15).rho)


def sod_tables() -> None:
    print("\n## Sod (Toro test 1, [-0.5, 0.5], t = 0.15): L1(rho) and observed order")
    variants = {
        "default (Gaussian, variable h, summation, SSP-RK3, Courant 1.0)": {},
        "SSP-RK2, Courant 0.3": {"integrator": "ssp_rk2", "courant": 0.3},
        "wide Gaussian (3.5h)": {"kernel": "wide_gaussian"},
        "quartic kernel (12)": {"kernel": "quartic"},
        "constant h (no variable_smoothing_length)": {"effects": {"artificial_viscosity": {}, "mirror_particles": {}}},
    }
    ns = (200, 400, 800, 1600, 3200)
    print("| variant | " + " | ".join(str(n) for n in ns) + " | order 200-1600 |")
    print("|---|" + "---|" * (len(ns) + 1))
    for label, overrides in variants.items():
        errors = [sod_l1(n, **overrides) for n in ns]
        slope = -np.polyfit(np.log(ns[:4]), np.log(errors[:4]), 1)[0]
        print(f"| {label} | " + " | ".join(f"{e:.2e}" for e in errors) + f" | {slope:.2f} |", flush=True)
    print("\nOther variants at N = 400:")
    for label, overrides in {
        "density continuity (13)": {"density": "continuity"},
        "density normalised (14)": {"density": "normalised"},
        "ssp_rk2 at courant 1.0": {"integrator": "ssp_rk2"},
        "equal spacing": {"spacing": "equal_spacing"},
        "pair h harmonic": {"pair_h": "harmonic"},
        "pair h (25) as printed, h_factor 2.6": {"pair_h": "eq25", "h_factor": 2.6},
    }.items():
        print(f"- {label}: L1(rho) = {sod_l1(400, **overrides):.3e}", flush=True)


def step_study() -> None:
    """L1(rho), steps and CPU time of Sod over the integrator and the Courant factor."""
    print("\n## Time step: Sod L1(rho), steps and CPU s (one run each, warm process) by integrator and Courant factor")
    ns = (400, 1600, 3200)
    print("| integrator | courant | " + " | ".join(f"N = {n}: L1, steps, CPU s" for n in ns) + " |")
    print("|---|---|" + "---|" * len(ns))
    sod_l1(50)
    for integrator, courants in (("ssp_rk2", (0.3, 0.5, 0.7, 1.0)), ("ssp_rk3", (0.3, 0.5, 0.7, 1.0))):
        for courant in courants:
            cells = []
            for n in ns:
                config = FluidConfig(
                    regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)),
                    n_particles=n,
                    integrator=integrator,
                    courant=courant,
                )
                cpu = time.process_time()
                solver = SPHSolver(config)
                solver.advance(0.15)
                cpu = time.process_time() - cpu
                f = solver.fields()
                cells.append(f"{l1_error(f['rho'], SOD.sample(f['x'], 0.15).rho):.3e}, {solver.steps}, {cpu:.3f}")
            print(f"| {integrator} | {courant} | " + " | ".join(cells) + " |", flush=True)


def wall_heating() -> None:
    print("\n## Wall heating at a piston (gas rho = p = 1 at rest, piston at 0.5 into it, t = 0.4)")
    gas = GasState(1.0, 0.0, 1.0)
    exact = piston_shock(gas, 0.5, gamma=1.4, gas_side="right")
    e_exact = exact.behind.p / (0.4 * exact.behind.rho)
    for n in (400, 1600):
        config = FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=n, left_wall="moving")
        solver = SPHSolver(config)
        solver.advance(0.4, left=WallPath.linear(0.0, 0.4, 0.0, 0.2, 0.5, 0.5))
        f = solver.fields()
        first = np.argsort(f["x"])[:3]
        print(
            f"- N = {n}: e of the 3 particles at the piston / exact = "
            + ", ".join(f"{f['e'][k] / e_exact:.3f}" for k in first)
            + "; rho / exact = "
            + ", ".join(f"{f['rho'][k] / exact.behind.rho:.3f}" for k in first)
            + f"; wall pressure ({config.wall_pressure}) / exact = "
            f"{solver.wall_pressure('left') / exact.behind.p:.4f}"
        )


def energy_conservation() -> None:
    config = FluidConfig(
        regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=400
    )
    solver = SPHSolver(config)
    e0 = solver.diagnostics()["total_energy"]
    solver.advance(0.6)
    d = solver.diagnostics()
    print(
        f"\n## Closed tube, Sod N = 400 to t = 0.6: relative total-energy change "
        f"{d['total_energy'] / e0 - 1:+.2e}, {d['steps']} steps"
    )


PARTS = {"fig7": fig7_table, "sod": sod_tables, "step": step_study, "wall": wall_heating, "energy": energy_conservation}

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=sorted(PARTS), action="append", help="one part (repeatable); all when none")
    for part in parser.parse_args().part or PARTS:
        PARTS[part]()
