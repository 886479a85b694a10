"""``cosim plan``: what a run will do, as text and as plain data, without running it."""

from __future__ import annotations

import math
from typing import Any, Mapping

import fluid

from ..scenario import ParameterRole
from ..scene import STRUCTURE_EFFECTS
from .build import RunPlan
from .estimate import Estimate


def plan_data(plan: RunPlan, estimate: Estimate | None = None, unavailable: str | None = None) -> dict[str, Any]:
    """Plain data (``cosim plan --json``): FMUs, effects per side, strategy, steps, estimate
    (``unavailable``: why there is none, :class:`~cosim.plan.estimate.EstimateUnavailable`)."""
    scenario = plan.scenario
    mode, timing = scenario.coupling.mode, scenario.timing
    structure_effects = scenario.structure.effects if scenario.uses_structure and scenario.structure else {}
    out = {
        "scenario": str(scenario.source),
        "coupling": {"mode": mode.name, "summary": mode.summary},
        "fmus": {
            side.label: {"name": side.fmu.name, "path": str(side.fmu.path), "origin": side.origin}
            for side in plan.sides
        },
        "effects": {
            "fluid": {name: dict(params) for name, params in scenario.fluid.effects.items()},
            "fluid_not_computed": [name for name in fluid.EFFECTS if name not in scenario.fluid.effects],
            "structure": {name: dict(params) for name, params in structure_effects.items()},
        },
        "structure_parameters": dict(plan.structure.parameters) if plan.structure is not None else None,
        "strategy": {
            "name": plan.strategy.name,
            "summary": plan.strategy.summary,
            "options": {key: getattr(plan.strategy, key) for key in plan.strategy.options},
        },
        "strategy_choice": plan.strategy_choice.data() if plan.strategy_choice is not None else None,
        "coupling_steps": timing.n_steps,
        "coupling_step_s": timing.H,
        "start_time_s": timing.t0,
        "end_time_s": timing.t1,
        "n_particles": scenario.fluid.n_particles,
        "notes": list(plan.notes),
    }
    if plan.structure is not None:
        interface, structure, energy = scenario.interface, scenario.structure, plan.structure_energy
        assert interface is not None and structure is not None and energy is not None, "a plan with a structure"
        force, wall = interface.force, interface.wall_displacement
        out["force_connection"] = {
            "from": "fluid.wall_pressure",
            "to": "structure.force",
            "factor": force.factor,
            "offset": force.offset,
        }
        out["structure_axis"] = {
            "orientation": structure.orientation,
            "rest_position": structure.rest_position,
            "wall_displacement": {"factor": wall.factor, "offset": wall.offset},
        }
        out["structure_energy"] = dict(energy.sources) if energy.available else {"not_available": energy.why_not()}
    if estimate is not None:
        out["estimate"] = {
            "method": "short probe runs of the scene's fluid in-process: the cost per CFL sub-step at the run's "
            "particles, the sub-steps from the whole run at fewer particles (dt scales with the spacing); "
            "the builtin structure's step probed; the master's measured cost per step",
            "fluid_substeps": estimate.fluid_substeps,
            "substeps_per_step": estimate.substeps_per_step,
            "first_cfl_step_s": estimate.first_cfl_step,
            "seconds_per_substep": estimate.seconds_per_substep,
            "fluid_outputs_seconds_per_step": estimate.fluid_outputs_seconds,
            "structure_seconds_per_step": (
                None if math.isnan(estimate.structure_seconds) else estimate.structure_seconds
            ),
            "master_seconds_per_step": estimate.master_seconds,
            "total_seconds": estimate.total_seconds,
            "probe_steps": estimate.probe_steps,
            "probe_substeps": estimate.probe_substeps,
            "coarse_particles": estimate.coarse_particles,
            "probe_wall_seconds": estimate.probe_wall_seconds,
            "extrapolated_from_steps": estimate.extrapolated_from or None,
        }
    elif unavailable is not None:
        out["estimate"] = {"not_available": unavailable}
    return out


def plan_text(plan: RunPlan, estimate: Estimate | None = None, unavailable: str | None = None) -> str:
    """The human-readable plan printed by ``cosim plan``."""
    d = plan_data(plan, estimate, unavailable)
    lines = [
        f"plan of {d['scenario']} (nothing is built or run)",
        f"  coupling       {d['coupling']['mode']}: {d['coupling']['summary']}",
        "  FMUs",
    ]
    for label, fmu in d["fmus"].items():
        lines.append(f"    {label:<12} {fmu['name']}  {fmu['path']}  ({fmu['origin']})")
    if "structure" not in d["fmus"]:
        lines.append("    structure    none: the scene needs no structure, none is built, loaded or instantiated")
    lines.append(
        _block(
            "fluid effects",
            [f"{n} {_params(p)}" for n, p in d["effects"]["fluid"].items()]
            or ["none: the pressure terms of (21)-(22) only"],
        )
    )
    if d["effects"]["fluid_not_computed"]:
        lines.append(f"  {'':<14} not computed: {', '.join(d['effects']['fluid_not_computed'])}")
    if plan.structure is not None:
        lines.append(_block("structure", _structure_rows(plan, d)))
        parameters = ", ".join(f"{k} = {v}" for k, v in d["structure_parameters"].items())
        lines.append(f"  {'FMU parameters':<14} {parameters}")
        axis, wall = d["structure_axis"], d["structure_axis"]["wall_displacement"]
        lines.append(
            f"  {'axis':<14} {axis['orientation']}, at rest at {axis['rest_position']:g}: the gas's wall "
            f"moves by {wall['factor']:g} x displacement + {wall['offset']:g}"
        )
        energy = d["structure_energy"]
        lines.append(
            _block(
                "energies",
                [f"not available: {energy['not_available']}"]
                if "not_available" in energy
                else [f"{term}: {source}" for term, source in energy.items()],
            )
        )
    strategy = d["strategy"]
    options = ", ".join(f"{k}: {v}" for k, v in strategy["options"].items())
    lines.append(f"  strategy       {strategy['name']}{f' ({options})' if options else ''}: {strategy['summary']}")
    if plan.strategy_choice is not None:
        lines.append(_block("chosen (auto)", plan.strategy_choice.text().splitlines()))
    lines.append(
        f"  coupling steps {d['coupling_steps']} of {d['coupling_step_s']:g} s, from {d['start_time_s']:g} s "
        f"to {d['end_time_s']:g} s"
    )
    if estimate is not None:
        e = d["estimate"]
        lines.append(
            f"  fluid steps    ~{e['fluid_substeps']} CFL sub-steps ({e['substeps_per_step']:.2f} per "
            f"coupling step; initial CFL step {e['first_cfl_step_s']:.3g} s), {d['n_particles']} particles"
        )
        structure = e["structure_seconds_per_step"]
        parts = [
            f"fluid {estimate.coupling_steps * estimate.substeps_per_step * estimate.seconds_per_substep:.3g} s "
            f"({e['seconds_per_substep'] * 1e6:.3g} us per sub-step)",
            f"fluid outputs {estimate.coupling_steps * e['fluid_outputs_seconds_per_step']:.3g} s",
            "structure "
            + ("not estimated (foreign FMU)" if structure is None else f"{estimate.coupling_steps * structure:.3g} s"),
            f"master {estimate.coupling_steps * e['master_seconds_per_step']:.3g} s",
        ]
        lines.append(f"  cost estimate  ~{e['total_seconds']:.3g} s of wall time: " + ", ".join(parts))
        whole = (
            f"the first {e['extrapolated_from_steps']} coupling steps at {e['coarse_particles']} (sub-steps, "
            "extrapolated to the whole run)"
            if e["extrapolated_from_steps"]
            else f"the whole run at {e['coarse_particles']} (sub-steps)"
        )
        lines.append(
            f"  {'':<14} probes in-process ({e['probe_wall_seconds']:.2f} s): the first "
            f"{e['probe_steps']:.3g} coupling steps at {d['n_particles']} particles (cost per sub-step), "
            f"{whole}, walls at rest; measured accuracy: docs/explanation/scenes.md"
        )
    elif unavailable is not None:
        lines.append(f"  cost estimate  not available: {unavailable}")
    for k, note in enumerate(d["notes"]):
        lines.append(f"  {'notes' if k == 0 else '':<14} {note}")
    return "\n".join(lines)


def _structure_rows(plan: RunPlan, d: Mapping[str, Any]) -> list[str]:
    structure, interface = plan.scenario.structure, plan.scenario.interface
    assert structure is not None, "rows of a plan with a structure"
    rows = []
    by_effect: dict[str, list[ParameterRole]] = {}
    for row in structure.parameter_roles:
        by_effect.setdefault(row.effect, []).append(row)
    for name in STRUCTURE_EFFECTS:
        params = d["effects"]["structure"].get(name)
        set_ = ", ".join(
            f"{r.fmu_name} = {r.value:g}" if r.fmu_name else f"{r.role}: not set (no such FMU parameter)"
            for r in by_effect.get(name, [])
        )
        rows.append(
            f"{name} {_params(params)} -> {set_}"
            if params is not None
            else f"{name} not named: {set_ or 'nothing to set'}"
        )
    conn = d.get("force_connection")
    if conn is not None and interface is not None:
        rows.append(
            f"ambient_pressure {{pressure: {interface.ambient_pressure:g}}} "
            f"(piston.ambient_pressure) -> force = {conn['factor']:g} p + {conn['offset']:g} N"
        )
    return rows


def _block(title: str, rows: list[str]) -> str:
    return "\n".join(f"  {title if k == 0 else '':<14} {row}" for k, row in enumerate(rows))


def _params(params: Mapping[str, Any] | None) -> str:
    if not params:
        return "{}"
    return "{" + ", ".join(f"{k}: {v:g}" if isinstance(v, float) else f"{k}: {v}" for k, v in params.items()) + "}"
