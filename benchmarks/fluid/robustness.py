"""Robustness tables of docs/measurements/fluid.md: energy forms, the energy time step, wall pressures,
the repulsion's time step and the smallest steps of the hard cases.

Run:  .venv/bin/python benchmarks/fluid/robustness.py [--part energy|step|wall|repulsion|hard|cost]...

``hard`` runs the six scenarios of ``scenarios/hard`` through ``cosim`` (the FMUs run in this
process) and records, for every SPH solver they create, the smallest time step against the CFL
step of the initial state (``SPHSolver.diagnostics()["smallest_step"] / ["initial_step"]``): the
margin of ``min_step_fraction``.  Every other part uses ``fluid.SPHSolver`` alone.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fluid import ENERGY_EQUATIONS, WALL_PRESSURES, FluidConfig, GasRegion, SimulationError, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock, reflected_shock, solve_riemann
from fluid.verification import l1_error

ROOT = Path(__file__).resolve().parents[2]
T_FIG7 = 0.743e-3
FIG7 = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6))
SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
COLD, HOT = (1.0, 0.0, 1e2), (1.0, 0.0, 1e6)


def fig7(n, **overrides):
    return FluidConfig(
        regions=(GasRegion(0.0, 0.5, 1.0, 0.0, 1e5), GasRegion(0.5, 1.0, 10.0, 0.0, 1e6)), n_particles=n, **overrides
    )


def sod(n, **overrides):
    return FluidConfig(
        regions=(GasRegion(-0.5, 0.0, 1.0, 0.0, 1.0), GasRegion(0.0, 0.5, 0.125, 0.0, 0.1)), n_particles=n, **overrides
    )


def strong(n=300, **overrides):
    return FluidConfig(regions=(GasRegion(0.0, 0.5, *COLD), GasRegion(0.5, 1.0, *HOT)), n_particles=n, **overrides)


def energy_forms() -> None:
    print("\n## Energy equation x time step: Fig. 7, Sod, and the 1e4 contact (300 particles, 0.6 ms)")
    print(
        "| energy equation | conservative step | Fig. 7 500: L1 rho / u / p | Fig. 7 4000: L1 rho / u / p "
        "| Sod L1(rho) 400 / 1600 | strong contact |"
    )
    print("|---|---|---|---|---|---|")
    for energy in ENERGY_EQUATIONS:
        for conservative in (False, True):
            options = {"energy_equation": energy, "conservative_energy_step": conservative}
            cells = []
            for n in (500, 4000):
                solver = SPHSolver(fig7(n, **options))
                solver.advance(T_FIG7)
                f = solver.fields()
                exact = FIG7.sample(f["x"], T_FIG7, x0=0.5)
                cells.append(
                    f"{l1_error(f['rho'], exact.rho):.4e} / {l1_error(f['u'], exact.u):.4g} / "
                    f"{l1_error(f['p'], exact.p):.4g}"
                )
            sods = []
            for n in (400, 1600):
                solver = SPHSolver(sod(n, **options))
                solver.advance(0.15)
                f = solver.fields()
                sods.append(f"{l1_error(f['rho'], SOD.sample(f['x'], 0.15).rho):.4e}")
            solver = SPHSolver(strong(**options))
            try:
                solver.advance(6e-4)
                d = solver.diagnostics()
                ordered = bool(np.all(np.diff(solver.fields()["x"]) > 0))
                outcome = f"finished, min e = {d['min_e']:.4g} J/kg, ordered {ordered}"
            except SimulationError as exc:
                outcome = "stopped: " + str(exc).split(":")[0] + f" (t = {solver.t:.3g} s)"
            print(
                f"| {energy} | {conservative} | {cells[0]} | {cells[1]} | {' / '.join(sods)} | {outcome} |", flush=True
            )


def energy_step() -> None:
    print("\n## Total energy of a closed tube: relative change")
    print("| case | steps | plain Runge-Kutta | conservative energy step |")
    print("|---|---|---|---|")
    for label, config, t_end in (
        ("1e4 contact, 300 particles, to 0.6 ms", strong, 6e-4),
        ("Sod, 400 particles, to 0.6", lambda **o: sod(400, **o), 0.6),
    ):
        changes, steps = [], 0
        for conservative in (False, True):
            solver = SPHSolver(config(conservative_energy_step=conservative))
            e0 = solver.diagnostics()["total_energy"]
            solver.advance(t_end)
            changes.append(solver.diagnostics()["total_energy"] / e0 - 1.0)
            steps = solver.steps
        print(f"| {label} | {steps} | {changes[0]:+.2e} | {changes[1]:+.2e} |", flush=True)


def _run_wall(estimate, make_config, t_end, path=None, side="left"):
    solver = SPHSolver(make_config(wall_pressure=estimate))
    solver.advance(t_end, **({"left": path} if path is not None else {}))
    return solver, solver.wall_pressure(side)


def _tube(regions, n, **overrides):
    return lambda **o: FluidConfig(regions=regions, n_particles=n, left_wall="moving", **overrides, **o)


def wall_pressures() -> None:
    print("\n## Wall pressure estimates against exact values (relative error; Pa where stated)")
    gas = GasState(1.0, 0.0, 1.0)
    piston = piston_shock(gas, 0.5, gamma=1.4, gas_side="right")
    post = piston.behind
    reflected = reflected_shock(GasState(1.0, 0.0, 1.0), post, gamma=1.4)
    t_reflect = 0.5 / piston.speed + 0.3
    incident = solve_riemann(COLD, HOT)
    strong_post = GasState(incident.rho_star_left, incident.u_star, incident.p_star)
    strong_reflected = piston_shock(strong_post, 0.0, gas_side="right").behind.p
    names = list(WALL_PRESSURES)
    print("| case | exact | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    at_rest = (GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),)
    rows = {
        "gas at rest (Fig. 7 tube, t = 0), left": (
            1e5,
            lambda e: SPHSolver(fig7(500, wall_pressure=e)).wall_pressure("left"),
        ),
        "Fig. 7, 500 particles, t = 0.743 ms, left": (
            1e5,
            lambda e: _run_wall(e, lambda **o: fig7(500, **o), T_FIG7)[1],
        ),
        "Fig. 7, 1000 particles, t = 0.743 ms, left": (
            1e5,
            lambda e: _run_wall(e, lambda **o: fig7(1000, **o), T_FIG7)[1],
        ),
        "piston at 0.5 into gas at rest (400 particles, t = 0.4)": (
            post.p,
            lambda e: _run_wall(e, _tube(at_rest, 400), 0.4, WallPath.linear(0.0, 0.4, 0.0, 0.2, 0.5, 0.5))[1],
        ),
        "shock reflected from a fixed wall (600 particles), right": (
            reflected.behind.p,
            lambda e: _run_wall(
                e,
                _tube((GasRegion(0.0, 0.5, post.rho, post.u, post.p), GasRegion(0.5, 1.0, 1.0, 0.0, 1.0)), 600),
                t_reflect,
                WallPath.linear(0.0, t_reflect, 0.0, post.u * t_reflect, post.u, post.u),
                side="right",
            )[1],
        ),
        "1e4 shock reflected from a wall at rest (300 particles, 0.75 ms)": (
            strong_reflected,
            lambda e: _run_wall(
                e, lambda **o: strong(left_wall="moving", **o), 7.5e-4, WallPath.at_rest(0.0, 7.5e-4, 0.0)
            )[1],
        ),
    }
    for label, (exact, value) in rows.items():
        cells = []
        for name in names:
            v = value(name)
            cells.append(f"{v / exact - 1:+.4f}")
        print(f"| {label} | {exact:.5g} Pa | " + " | ".join(cells) + " |", flush=True)
    # the smallest value during a withdrawal at 2.67 c (scenarios/hard/near_vacuum.yaml), every 1e-5 s
    exact_tail = 1e5 * (1 - 0.2 * 1e3 / math.sqrt(1.4e5)) ** 7
    cells = []
    for name in names:
        solver = SPHSolver(
            FluidConfig(
                regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e5),), n_particles=300, left_wall="moving", wall_pressure=name
            )
        )
        values = []
        for k in range(60):
            t0, t1 = k * 1e-5, (k + 1) * 1e-5
            solver.advance(t1, left=WallPath.linear(t0, t1, -1e3 * t0, -1e3 * t1, -1e3, -1e3))
            values.append(solver.wall_pressure("left"))
        cells.append(f"min {min(values):.4g}, at 0.6 ms {values[-1]:.4g}")
    print(f"| withdrawal at 2.67 c (300 particles), Pa | {exact_tail:.4g} | " + " | ".join(cells) + " |")
    # the response to the wall's motion within one 1e-5 s step (light piston: 200 particles)
    cells = []
    for name in names:
        solver = SPHSolver(
            FluidConfig(
                regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e5),), n_particles=200, left_wall="moving", wall_pressure=name
            )
        )
        state = solver.save_state()
        slopes = []
        for v in (-13.37, 13.37):
            solver.restore_state(state)
            p0 = solver.wall_pressure("left")
            solver.advance(1e-5, left=WallPath.hermite(0.0, 1e-5, 0.0, 0.5 * v * 1e-5, 0.0, v))
            slopes.append((solver.wall_pressure("left") - p0) / v / math.sqrt(1.4e5))
        cells.append(f"{slopes[0]:.2f} / {slopes[1]:.2f}")
    print(
        "| response to the wall velocity after one 1e-5 s step, in rho c (withdrawing / pushing) | 1 / 1 | "
        + " | ".join(cells)
        + " |"
    )
    # energy consistency on the piston: the reported pressure's work against the wall's work on the gas
    cells = []
    for name in names:
        solver, _ = _run_wall(name, _tube(at_rest, 400), 0.4, WallPath.linear(0.0, 0.4, 0.0, 0.2, 0.5, 0.5))
        d = solver.diagnostics()
        cells.append(f"{d['wall_pressure_work_left'] / d['wall_work_left'] - 1:+.2e}")
    print("| piston: work of the estimate / work the wall did on the gas - 1 | 0 | " + " | ".join(cells) + " |")


def repulsion() -> None:
    print("\n## Wall repulsion (27): CFL sub-steps")
    base = {"artificial_viscosity": {}, "mirror_particles": {}, "variable_smoothing_length": {}}
    steps = {}
    for label, effects in (("without", base), ("with wall_repulsion", {**base, "wall_repulsion": {}})):
        solver = SPHSolver(fig7(500, effects=effects))
        start = time.perf_counter()
        solver.advance(5e-3)
        steps[label] = solver.steps
        print(
            f"- Fig. 7 tube, 500 particles, rigid walls, to 5 ms, {label}: {solver.steps} steps, "
            f"{time.perf_counter() - start:.2f} s, particles outside {solver.diagnostics()['particles_outside']}"
        )
    solver = SPHSolver(
        FluidConfig(
            regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
            n_particles=200,
            left_wall="moving",
            effects={**base, "wall_repulsion": {}},
        )
    )
    speed = 2.0 * math.sqrt(1.4)
    worst = 0.0
    for k in range(20):
        t0, t1 = 0.01 * k, 0.01 * (k + 1)
        solver.advance(t1, left=WallPath.linear(t0, t1, speed * t0, speed * t1, speed, speed))
        worst = max(worst, solver.diagnostics()["max_penetration"])
    print(
        f"- piston driven in at Mach 2 with wall_repulsion (200 particles, to 0.2): {solver.steps} steps, "
        f"min e {solver.diagnostics()['min_e']:.4g}, largest penetration {worst:g} m"
    )


def hard_cases() -> None:
    import fluid.solver as solver_module
    from cosim.master import run
    from cosim.scenario import load_scenario

    print("\n## Hard cases (scenarios/hard, through the FMUs): smallest SPH step / initial CFL step")
    seen = []
    advance = solver_module.SPHSolver.advance

    def recording_advance(self, *args, **kwargs):
        if self not in seen:
            seen.append(self)
        return advance(self, *args, **kwargs)

    solver_module.SPHSolver.advance = recording_advance
    try:
        for case in ("light_piston", "strong_shock", "near_vacuum", "stiff_spring", "hard_compression", "long_run"):
            seen.clear()
            scenario = load_scenario(ROOT / "scenarios" / "hard" / f"{case}.yaml", ["output.snapshot_times=[]"])
            with tempfile.TemporaryDirectory() as scratch:
                start = time.perf_counter()
                summary = run(scenario, Path(scratch) / "run.h5", overwrite=True, progress=False)
                seconds = time.perf_counter() - start
            ratios = [s.diagnostics()["smallest_step"] / s.diagnostics()["initial_step"] for s in seen]
            print(f"- {case}: {min(ratios):.3g} ({summary.reason}, {seconds:.1f} s)", flush=True)
    finally:
        solver_module.SPHSolver.advance = advance


def cost(repeats: int = 7) -> None:
    import statistics

    print(
        f"\n## Cost of the conservative energy step: Sod to t = 0.15, process CPU s, {repeats} interleaved "
        "repeats, median (min)"
    )
    print("| N | conservative_energy_step=True | False | ratio of medians (of minima) |")
    print("|---|---|---|---|")
    SPHSolver(sod(50)).advance(0.01)
    SPHSolver(sod(50, conservative_energy_step=False)).advance(0.01)
    for n in (396, 3204):
        times = {True: [], False: []}
        for _ in range(repeats):
            for conservative in (True, False):
                start = time.process_time()
                SPHSolver(sod(n, conservative_energy_step=conservative)).advance(0.15)
                times[conservative].append(time.process_time() - start)
        med = {k: statistics.median(v) for k, v in times.items()}
        low = {k: min(v) for k, v in times.items()}
        print(
            f"| {n} | {med[True]:.3f} ({low[True]:.3f}) | {med[False]:.3f} ({low[False]:.3f}) | "
            f"{med[True] / med[False]:.3f} ({low[True] / low[False]:.3f}) |",
            flush=True,
        )


PARTS = {
    "energy": energy_forms,
    "step": energy_step,
    "wall": wall_pressures,
    "repulsion": repulsion,
    "hard": hard_cases,
    "cost": cost,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", action="append", choices=sorted(PARTS), help="default: all")
    args = parser.parse_args()
    for name in args.part or PARTS:
        PARTS[name]()


if __name__ == "__main__":
    sys.exit(main())
