"""What a run will cost, estimated without running it: two short probes of the scene's own fluid.

``cosim plan`` runs the fluid package in-process (the solver inside the fluid FMU, with the
scene's configuration: its effects, kernel, regions), the piston's wall held at rest:

1. *cost probe*: the first :data:`PROBE_FRACTION` of the coupling steps (at most
   :data:`PROBE_SECONDS` of wall time) at the run's particle count, warm (a first solver loads the
   compiled kernels and is not timed): seconds per CFL sub-step and per communication step's
   outputs;
2. *time-step probe*: the whole run at 1/r of the particles (r >= 4, chosen so it takes about
   :data:`COARSE_SECONDS`): the CFL step (26) is proportional to h, so to the particle spacing,
   and the run's step at t is the coarse one times N0/N; each coupling step of H takes
   ceil(H / dt) sub-steps, as the solver lands on every communication point.

The structure's per-step work (HHT step and the outputs the builtin FMU publishes) is probed the
same way with the structure package; the master and the FMI calls through pythonfmu cost the
constant :data:`MASTER_STEP_SECONDS` measured by ``benchmarks/cosim/bench_overhead.py``.
Estimate = coupling steps x (fluid outputs + structure step + master step) + fluid sub-steps x
seconds per sub-step.  The wall is at rest in both probes: a piston that compresses the gas
makes the real steps smaller.  ``benchmarks/effects/bench_effects.py --part estimates`` measures
the error on real runs.

Both probes are bounded in wall time whatever the scene: the cost probe advances in slices of at
most :data:`SLICE_SUBSTEPS` CFL steps and stops after :data:`PROBE_SECONDS`; the time-step probe
stops after :data:`COARSE_BUDGET_SECONDS` and extrapolates its sub-steps to the whole run
(``Estimate.extrapolated_from``). A probe the solvers refuse or that fails (a gas whose time step
collapses, a structure parameter out of range, too little memory) raises
:class:`EstimateUnavailable` naming why: the plan is still printed, with that reason.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Mapping, TypedDict

import numpy as np

import fluid
from fluid.core_kernels import cfl_step
from fmus.specs import STRUCTURE
from structure import (
    CubicSpringModel,
    HHTStepper,
    NewtonConvergenceError,
    StructuralModel,
    StructureInputError,
    kinetic_energy,
    piston_model,
    strain_energy,
)

from ..errors import CosimError
from .build import RunPlan

#: the master's own cost per coupling step with two trivial pythonfmu FMUs (six FMI calls), measured
#: by benchmarks/cosim/bench_overhead.py (docs/reference/scenario.md: 13.2 us)
MASTER_STEP_SECONDS = 13.2e-6
#: the cost probe: the first PROBE_FRACTION of the coupling steps, within PROBE_SECONDS of wall time
PROBE_FRACTION = 0.05
PROBE_SECONDS = 0.5
#: the time-step probe's target wall time, and its smallest coarsening and particle count
COARSE_SECONDS = 1.0
COARSE_RATIO = 4
COARSE_MIN_PARTICLES = 50
#: coupling steps per advance of the time-step probe (each spans several coarse CFL steps)
COARSE_CHUNK = 8
#: the time-step probe stops after this much wall time and extrapolates to the whole run
COARSE_BUDGET_SECONDS = 5.0
#: the most CFL sub-steps of one advance of the cost probe (a coupling step is cut into slices)
SLICE_SUBSTEPS = 200
#: what the solvers raise when a probe cannot go on; each becomes EstimateUnavailable
PROBE_FAILURES = (
    fluid.ConfigError,
    fluid.SimulationError,
    StructureInputError,
    NewtonConvergenceError,
    MemoryError,
    ArithmeticError,
)


class EstimateUnavailable(CosimError):
    """The cost probe could not run the scene (the message says why); the plan itself stands."""


@dataclass(frozen=True)
class Estimate:
    """A run's cost, estimated; per coupling step unless named otherwise."""

    coupling_steps: int
    fluid_substeps: int  #: CFL sub-steps of the whole run (time-step probe)
    first_cfl_step: float  #: the fluid's CFL time step at the start [s]
    seconds_per_substep: float
    fluid_outputs_seconds: float  #: the fluid FMU's outputs per communication step
    structure_seconds: float  #: the structure FMU's step (0 without a structure; nan if foreign)
    master_seconds: float
    probe_steps: float  #: coupling steps of the cost probe (a fraction when one step is probed in slices)
    probe_substeps: int  #: its CFL sub-steps (the run's own over that window: same solver and grid)
    coarse_particles: int  #: particles of the time-step probe
    probe_wall_seconds: float  #: both probes
    extrapolated_from: int = 0  #: coupling steps the time-step probe ran before its budget (0: all)

    @property
    def substeps_per_step(self) -> float:
        return self.fluid_substeps / self.coupling_steps

    @property
    def seconds_per_step(self) -> float:
        structure = 0.0 if math.isnan(self.structure_seconds) else self.structure_seconds
        return (
            self.substeps_per_step * self.seconds_per_substep
            + self.fluid_outputs_seconds
            + structure
            + self.master_seconds
        )

    @property
    def total_seconds(self) -> float:
        return self.coupling_steps * self.seconds_per_step


def estimate_run(plan: RunPlan) -> Estimate:
    """Probe the plan's fluid (and builtin structure) in-process; see the module docstring."""
    try:
        return _estimate(plan)
    except PROBE_FAILURES as exc:
        what = "memory" if isinstance(exc, MemoryError) else f"{type(exc).__name__}"
        raise EstimateUnavailable(f"the cost probe could not run this scene ({what}): {exc}") from None


def _estimate(plan: RunPlan) -> Estimate:
    tic = time.perf_counter()
    scenario = plan.scenario
    if scenario.fluid.dimension != 1:
        raise EstimateUnavailable(
            "the cost probe runs the 1D fluid only (fluid.dimension 1); this scene's fluid "
            f"is {scenario.fluid.dimension}D"
        )
    H, n_steps = scenario.timing.H, scenario.timing.n_steps
    mapping = scenario.fluid.config()
    cost = _cost_probe(fluid.FluidConfig.from_mapping(mapping), H, max(2, round(PROBE_FRACTION * n_steps)))
    substeps_per_step = cost["probe_substeps"] / cost["probe_steps"]
    fine_seconds = n_steps * substeps_per_step * cost["seconds_per_substep"]
    ratio = max(COARSE_RATIO, math.sqrt(fine_seconds / COARSE_SECONDS))
    coarse = max(COARSE_MIN_PARTICLES, min(mapping["n_particles"], round(mapping["n_particles"] / ratio)))
    substeps, ran = _coarse_substeps(mapping, coarse, H, n_steps)
    structure = 0.0
    if plan.structure is not None:
        builtin = scenario.structure is not None and scenario.structure.builtin
        structure = _probe_structure(plan.structure.parameters, H) if builtin else math.nan
    return Estimate(
        coupling_steps=n_steps,
        fluid_substeps=substeps,
        structure_seconds=structure,
        master_seconds=MASTER_STEP_SECONDS,
        coarse_particles=coarse,
        probe_wall_seconds=time.perf_counter() - tic,
        extrapolated_from=0 if ran == n_steps else ran,
        **cost,
    )


def _walls(solver: fluid.SPHSolver, config: fluid.FluidConfig, t0: float, t1: float) -> dict[str, fluid.WallPath]:
    return {
        side: fluid.WallPath.at_rest(t0, t1, solver.wall_position(side)[0])
        for side in ("left", "right")
        if getattr(config, f"{side}_wall") == "moving"
    }


class _CostProbe(TypedDict):
    """What the cost probe measured (the :class:`Estimate` fields of that name)."""

    first_cfl_step: float
    seconds_per_substep: float
    fluid_outputs_seconds: float
    probe_steps: float
    probe_substeps: int


def _cost_probe(config: fluid.FluidConfig, H: float, max_steps: int) -> _CostProbe:
    warm = fluid.SPHSolver(config)  # the first solver of a process loads the compiled kernels
    warm.advance(min(H, SLICE_SUBSTEPS * _first_cfl_step(warm)), **_walls(warm, config, 0.0, H))
    solver = fluid.SPHSolver(config)
    first_dt = _first_cfl_step(solver)
    slices = max(1, math.ceil(H / (SLICE_SUBSTEPS * first_dt)))  # a slow coupling step is probed in parts
    side = next((s for s in ("left", "right") if getattr(config, f"{s}_wall") == "moving"), "left")
    done = substeps = 0  # slices done, CFL sub-steps taken
    in_steps = in_outputs = 0.0
    start = time.perf_counter()
    while done < max_steps * slices:
        t0, t1 = done * H / slices, (done + 1) * H / slices
        tic = time.perf_counter()
        substeps += solver.advance(t1, **_walls(solver, config, t0, t1))
        toc = time.perf_counter()
        solver.diagnostics()  # what the fluid FMU publishes after every step
        solver.wall_pressure(side)
        in_outputs += time.perf_counter() - toc
        in_steps += toc - tic
        done += 1
        if time.perf_counter() - start > PROBE_SECONDS and done >= min(2, max_steps * slices):
            break
    return {
        "first_cfl_step": first_dt,
        "seconds_per_substep": in_steps / max(substeps, 1),
        "fluid_outputs_seconds": in_outputs / done,
        "probe_steps": done / slices,
        "probe_substeps": substeps,
    }


def _coarse_substeps(mapping: Mapping[str, Any], particles: int, H: float, n_steps: int) -> tuple[int, int]:
    """The run's CFL sub-steps from a run at ``particles`` (dt scales with the particle spacing),
    and the coupling steps that run covered within :data:`COARSE_BUDGET_SECONDS` (the rest is
    extrapolated at the sub-steps per coupling step so far)."""
    config = fluid.FluidConfig.from_mapping(dict(mapping, n_particles=particles))
    scale = particles / mapping["n_particles"]
    solver = fluid.SPHSolver(config)
    total, k = 0, 0
    start = time.perf_counter()
    while k < n_steps:
        k1 = min(n_steps, k + COARSE_CHUNK)
        taken = solver.advance(k1 * H, **_walls(solver, config, k * H, k1 * H))
        dt = (k1 - k) * H / taken * scale
        total += (k1 - k) * max(1, math.ceil(H / dt - 1e-9))
        k = k1
        if time.perf_counter() - start > COARSE_BUDGET_SECONDS and k < n_steps:
            return round(total * n_steps / k), k
    return total, k


def _first_cfl_step(solver: fluid.SPHSolver) -> float:
    """The CFL step (26) of the initial state: one right-hand side, nothing advanced."""
    state = solver.save_state()
    solver._particle_set()
    solver._rates()
    ws = solver._ws
    dt = float(cfl_step(ws.h, ws.signal, ws.n_real, solver.config.courant))
    solver.restore_state(state)
    return dt


def _probe_structure(parameters: Mapping[str, Any], H: float) -> float:
    """Seconds per coupling step of the builtin structure FMU's work: HHT step and its outputs."""
    p = {v.name: v.start for v in STRUCTURE.of_causality("parameter")}
    p.update(parameters)
    model: StructuralModel
    if p["stiffness_cubic"] == 0.0:
        model = piston_model(p["mass"], p["damping"], p["stiffness"])
    else:
        model = CubicSpringModel(p["mass"], p["damping"], p["stiffness"], p["stiffness_cubic"])
    stepper = HHTStepper(model, alpha=p["alpha"], newton_tol=p["newton_tol"], newton_max_iter=p["newton_max_iter"])
    state = stepper.initial_state(0.0, p["x0"], p["v0"], 0.0)
    load = -1e3  # a load that moves the piston by millimetres: the Newton path of a cubic spring works
    n = 200
    tic = time.perf_counter()
    for k in range(n):
        state = stepper.advance(state, (k + 1) * H, load, load, p["max_step"])
        model.equilibrium_acceleration(state.q, state.v, np.array([load]))
        kinetic_energy(model, state)
        strain_energy(model, state)
    return (time.perf_counter() - tic) / n
