"""Cost of the effects a scene names, and the accuracy of ``cosim plan``'s estimate.

Part ``costs``: the seed scenario (inviscid: artificial viscosity, mirror particles, variable h)
against the same scene with one more fluid effect each — the Navier-Stokes terms, heat
conduction, wall repulsion, a body force — and with fewer (no variable h; the rigid tube with no
structure FMU).  Each variant runs the whole co-simulation (``cosim.master.run``, both FMUs);
the variants are interleaved, ``--repeats`` rounds, so machine noise hits all alike; the table
gives the median CPU time of the process (the FMUs run in it; on a shared machine CPU time is the
steadier measure) and wall time, their ratios to the seed's medians, the fluid's CFL sub-steps
(an effect can change the time step as well as the cost per step) and the CPU time per sub-step.

Part ``structure``: the builtin structure FMU's work per coupling step (HHT step and the outputs
it publishes, timed in-process with the structure package as ``cosim plan`` probes it) for the
structure effects: spring and damping, no damping, a cubic spring (Newton iterations), none.

Part ``estimates``: for several scenes, ``cosim plan``'s estimate (``cosim.plan.estimate``)
against the real run: CFL sub-steps and wall time.

Run:  .venv/bin/python benchmarks/effects/bench_effects.py [--part costs|structure|estimates|all]
      [--end-time 5e-3] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
RIGID = ROOT / "scenarios" / "shock_tube_rigid.yaml"

VARIANTS = {  # label -> (scenario, overrides)
    "seed (inviscid: artificial viscosity, mirrors, variable h)": (SEED, ()),
    "+ Navier-Stokes terms (physical_viscosity, mu = 1.8e-5)": (SEED, ("fluid.effects.physical_viscosity=true",)),
    "+ heat_conduction (alpha = 1)": (SEED, ("fluid.effects.heat_conduction=true",)),
    "+ wall_repulsion (eq. 27)": (SEED, ("fluid.effects.wall_repulsion=true",)),
    "+ body_force (g = -9.81)": (SEED, ("fluid.effects.body_force=true",)),
    "+ all four": (
        SEED,
        (
            "fluid.effects.physical_viscosity=true",
            "fluid.effects.heat_conduction=true",
            "fluid.effects.wall_repulsion=true",
            "fluid.effects.body_force=true",
        ),
    ),
    "- variable h (constant h)": (SEED, ("fluid.effects.variable_smoothing_length=false",)),
    "coupling none (no structure FMU)": (SEED, ("coupling.mode=none",)),
}


def run_once(scenario_path, overrides, end_time, out_dir):
    from cosim.master import run
    from cosim.scenario import load_scenario

    scenario = load_scenario(scenario_path, [f"end_time={end_time!r}", "output.snapshot_times=[]", *overrides])
    fd, name = tempfile.mkstemp(suffix=".h5", dir=out_dir)
    os.close(fd)
    os.unlink(name)
    cpu = time.process_time()
    summary = run(scenario, name, progress=False)
    cpu = time.process_time() - cpu
    os.unlink(name)
    costs = summary.effect_costs
    return summary.wall_time_s, cpu, cfl_substeps(scenario, costs), costs


def cfl_substeps(scenario, costs) -> float:
    """The fluid's CFL sub-steps of a run: its pressure evaluations over the integrator's stages."""
    import fluid

    integrator = fluid.INTEGRATORS[fluid.FluidConfig.from_mapping(scenario.fluid.config()).integrator]
    return costs["fluid_core"]["pressure"]["evaluations"] / len(integrator.ALPHA)


def costs_table(end_time, repeats, out_dir):
    print(
        f"\n## Cost of the named effects: seed scenario to {end_time * 1e3:g} ms, {repeats} interleaved rounds, "
        f"load average {os.getloadavg()[0]:.2f} at the start"
    )
    times = {label: [] for label in VARIANTS}
    cpus = {label: [] for label in VARIANTS}
    steps, components = {}, {}
    for path, overrides in VARIANTS.values():  # warm: compiled kernels loaded, FMUs built
        run_once(path, overrides, min(end_time, 2e-4), out_dir)
    for _ in range(repeats):
        for label, (path, overrides) in VARIANTS.items():
            wall, cpu, substeps, costs = run_once(path, overrides, end_time, out_dir)
            times[label].append(wall)
            cpus[label].append(cpu)
            steps[label], components[label] = substeps, costs
    first = next(iter(VARIANTS))
    base, base_cpu = statistics.median(times[first]), statistics.median(cpus[first])
    print(
        "| scene | CPU s (median) | CPU ratio to seed | wall s (median) | wall ratio | fluid sub-steps | "
        "CPU us per sub-step | time in the added effects |"
    )
    print("|---|---|---|---|---|---|---|---|")
    base_fluid = set(components[next(iter(VARIANTS))]["fluid"])
    for label in VARIANTS:
        median, cpu = statistics.median(times[label]), statistics.median(cpus[label])
        added = {k: v for k, v in components[label]["fluid"].items() if k not in base_fluid}
        share = ", ".join(f"{k} {v['seconds']:.3f} s" for k, v in added.items()) or "-"
        print(
            f"| {label} | {cpu:.3f} | {cpu / base_cpu:.3f} | {median:.3f} | {median / base:.3f} | "
            f"{steps[label]:.0f} | {cpu / steps[label] * 1e6:.1f} | {share} |",
            flush=True,
        )


ESTIMATED = {  # label -> (scenario, overrides): the whole run unless end_time is overridden
    "seed (500 particles, 30 ms)": (SEED, ()),
    "seed, coupling one_way": (SEED, ("coupling.mode=one_way",)),
    "seed, coupling none": (SEED, ("coupling.mode=none",)),
    "seed + heat_conduction": (SEED, ("fluid.effects.heat_conduction=true",)),
    "seed, 1000 particles, 10 ms": (SEED, ("fluid.n_particles=1000", "end_time=0.01")),
    "rigid tube (0.8 ms)": (RIGID, ()),
    "rigid tube to 5 ms (reflected waves)": (RIGID, ("end_time=5.0e-3", "output.snapshot_times=[]")),
}


def estimates_table(out_dir):
    from cosim.master import run
    from cosim.plan import build_plan, estimate_run
    from cosim.scenario import load_scenario

    print(f"\n## cosim plan's estimate against the run (load average {os.getloadavg()[0]:.2f})")
    print("| scene | sub-steps estimated | run | error | wall time estimated s | run s | error | probe s |")
    print("|---|---|---|---|---|---|---|---|")
    for label, (path, overrides) in ESTIMATED.items():
        scenario = load_scenario(path, list(overrides))
        plan = build_plan(scenario, build=False)
        plan.close()
        tic = time.perf_counter()
        estimate = estimate_run(plan)
        probe = time.perf_counter() - tic
        out = Path(out_dir) / "estimate.h5"
        summary = run(scenario, out, overwrite=True, progress=False)
        substeps = cfl_substeps(scenario, summary.effect_costs)
        print(
            f"| {label} | {estimate.fluid_substeps} | {substeps:.0f} | {estimate.fluid_substeps / substeps - 1:+.0%} | "
            f"{estimate.total_seconds:.2f} | {summary.wall_time_s:.2f} | "
            f"{estimate.total_seconds / summary.wall_time_s - 1:+.0%} | {probe:.2f} |",
            flush=True,
        )


STRUCTURE_VARIANTS = {
    "spring + damping (the seed)": {"mass": 0.5, "stiffness": 1e5, "stiffness_cubic": 0.0, "damping": 0.01},
    "spring, damping off": {"mass": 0.5, "stiffness": 1e5, "stiffness_cubic": 0.0, "damping": 0.0},
    "cubic spring k3 = 1e9 N/m3 + damping": {"mass": 0.5, "stiffness": 1e5, "stiffness_cubic": 1e9, "damping": 0.01},
    "no spring, no damping": {"mass": 0.5, "stiffness": 0.0, "stiffness_cubic": 0.0, "damping": 0.0},
}


def structure_table(repeats):
    from cosim.plan.estimate import _probe_structure

    times = {label: [] for label in STRUCTURE_VARIANTS}
    for _ in range(repeats):
        for label, params in STRUCTURE_VARIANTS.items():
            times[label].append(_probe_structure(dict(params, alpha=-0.05), 1e-5))
    base = statistics.median(times[next(iter(STRUCTURE_VARIANTS))])
    print(f"\n## The builtin structure's work per coupling step (H = 1e-5 s), {repeats} interleaved rounds")
    print("| structure effects | us per step (median) | ratio |")
    print("|---|---|---|")
    for label, values in times.items():
        median = statistics.median(values)
        print(f"| {label} | {median * 1e6:.1f} | {median / base:.2f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", choices=("costs", "structure", "estimates", "all"), default="all")
    parser.add_argument("--end-time", type=float, default=5e-3)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as out_dir:
        if args.part in ("costs", "all"):
            costs_table(args.end_time, args.repeats, out_dir)
        if args.part in ("structure", "all"):
            structure_table(args.repeats)
        if args.part in ("estimates", "all"):
            estimates_table(out_dir)


if __name__ == "__main__":
    main()
