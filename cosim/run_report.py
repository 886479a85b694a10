"""What a finished run reports: its summary (printed by ``cosim run``, stored in the results
file as JSON), its energy balance written to ``/energy/balance/``, and the versions it ran with."""

from __future__ import annotations

import json
import platform
import sys
from dataclasses import dataclass, field
from typing import Any, Mapping

import h5py
import numpy as np

from . import __version__, costs, coupling_error, energy_balance, step_control
from .errors import CosimError
from .fmi import fmpy_version
from .guard import DivergenceGuard
from .results import ResultsWriter


@dataclass
class RunSummary:
    """What ``cosim run`` prints at the end; also stored as JSON in the results file."""

    results: str
    complete: bool
    reason: str
    strategy: str
    steps_done: int
    steps_planned: int
    wall_time_s: float
    fmu_calls: dict
    fluid_work_J: float
    structure_work_J: float
    interface_energy_J: float
    max_abs_displacement_m: float  #: from the rest position (structure.rest_position)
    effects: list
    snapshots: int
    extras: dict = field(default_factory=dict)
    effect_costs: dict = field(default_factory=dict)  #: cosim.scene.costs.effects_report
    warnings: list = field(default_factory=list)  #: cosim.guard.DivergenceGuard.final_warnings

    def text(self) -> str:
        calls = ", ".join(f"{name} {sum(c.values())}" for name, c in self.fmu_calls.items())
        lines = [
            f"{'complete' if self.complete else 'INCOMPLETE'}: {self.reason}",
            f"  results        {self.results}",
            f"  strategy       {self.strategy}",
            f"  steps          {self.steps_done} of {self.steps_planned}",
            f"  wall time      {self.wall_time_s:.3f} s",
            f"  FMU calls      {calls}",
            *(costs.summary_lines(self.effect_costs) or [f"  effects        {', '.join(self.effects) or 'none'}"]),
            f"  snapshots      {self.snapshots}",
        ]
        if self.strategy != "fluid_only":
            lines += [
                f"  fluid work     {self.fluid_work_J:.6g} J (done by the gas on the piston)",
                f"  structure work {self.structure_work_J:.6g} J (received by the structure)",
                f"  interface energy {self.interface_energy_J:.6g} J (created by the coupling; "
                f"{_relative(self.interface_energy_J, self.fluid_work_J)} of the fluid work)",
                f"  max |displacement| {self.max_abs_displacement_m:.6g} m",
            ]
        lines += extras_lines(self.extras)
        lines += [f"  WARNING        {text}" for text in self.warnings]
        return "\n".join(lines)


def extras_lines(extras: Mapping[str, Any]) -> list[str]:
    """The summary's lines for the strategy's report, the coupling error, the step control, the
    FMU log and the energy balance, each when the run has it."""
    lines = []
    report = extras.get("strategy")
    if report is not None and "iterations_mean" in report:
        lines.append(
            f"  iterations     {report['iterations_mean']:.3g} per step on average, at most "
            f"{report['iterations_max']} ({report['acceleration']['name']}); "
            f"{report['flagged_steps']} step(s) accepted unconverged"
        )
    choice = extras.get("strategy_choice")
    if choice is not None:
        lines.append(f"  chosen (auto)  {choice['reason']}")
    if "coupling_error" in extras:
        lines.append(coupling_error.summary_line(extras["coupling_error"]))
    if "step_control" in extras:
        lines.append(step_control.summary_line(extras["step_control"]))
    fmu_log = extras.get("fmu_log")
    if fmu_log is not None:
        lines.append(f"  FMU log        {fmu_log['file']} ({fmu_log['lines']} messages)")
    balance = extras.get("energy_balance")
    if balance is not None and "not_available" in balance:
        lines.append(f"  energy balance not available: {balance['not_available']}")
    elif balance is not None:
        terms = ", ".join(f"{k.replace('_', ' ')} {v:.3g}" for k, v in balance["contributors_J"].items())
        lines.append(
            f"  energy balance error {balance['error_J']:.3g} J at the end, at most "
            f"{balance['max_abs_error_J']:.3g} J = {balance['relative_error']:.2e} of the gross work of "
            f"the gas on the piston ({balance['scale_J']:.4g} J); terms [J]: {terms}"
        )
        computed = {
            term: source
            for term, source in balance.get("structure_energy", {}).items()
            if not source.startswith("FMU output")
        }
        if computed:
            lines.append(
                "  structure energy computed by the master: "
                + "; ".join(f"{term}: {source}" for term, source in computed.items())
            )
    return lines


def _relative(a: float, b: float) -> str:
    return f"{abs(a) / abs(b):.2e}" if b else "n/a"


def record_energy_balance(writer: ResultsWriter, plan: Any, guard: DivergenceGuard | None) -> dict[str, Any]:
    # plan: a cosim.plan.RunPlan (a sibling layer this module may not import: typed by its use)
    """``/energy/balance/`` from the recorded series; its summary (or why it is not available)."""
    writer.flush()
    results = writer.file
    assert results is not None, "the balance is recorded in the open results file"
    energy = plan.structure_energy
    off = (
        "; the divergence guard's energy-balance test was off (its interface-energy test ran)"
        if guard is not None and guard.balance_fraction is not None
        else ""
    )
    if energy is not None and not energy.available:
        return {"not_available": f"the structure's energy is not known: {energy.why_not()}{off}"}
    series = {path: results[path][()] for path in energy_balance.NEEDED if path in results}
    lacking = energy_balance.missing_outputs(series)
    if lacking:
        return {"not_available": f"the FMUs do not report {', '.join(lacking)}{off}"}
    interface = plan.scenario.interface
    ambient = interface.ambient_force
    balance = energy_balance.energy_balance(series, interface.area, ambient)
    names = ("system_energy", "balance_error") + energy_balance.CONTRIBUTORS
    out = writer.add_series("energy/balance", ("time",) + names)
    columns = [results["interface/time"][()], balance["total"], balance["error"]]
    columns += [balance[name] for name in energy_balance.CONTRIBUTORS]
    out.extend(zip(*columns))
    summary = energy_balance.summarise(balance, energy_balance.gross_wall_work(series, ambient))
    summary["structure_energy"] = dict(energy.sources)
    return summary


def max_abs_displacement(writer: ResultsWriter, rest: float) -> float:
    """The structure's largest displacement from its rest position (its own units and axis)."""
    try:
        writer.flush()
    except CosimError:
        pass  # the writer's fault is the run's reason already; what reached the file is read
    results = writer.file
    assert results is not None, "the displacement is read from the open results file"
    ds = results["interface/displacement"] if "interface/displacement" in results else None
    return float(np.max(np.abs(ds[()] - rest))) if ds is not None and ds.shape[0] else 0.0


def versions() -> dict:
    """The versions of the project and of the libraries a results file depends on."""
    return {
        "version_fsi_fmi": __version__,
        "version_fmpy": fmpy_version(),
        "version_numpy": np.__version__,
        "version_h5py": h5py.__version__,
        "version_python": sys.version.split()[0],
        "platform": platform.platform(),
    }


def summary_json(summary: RunSummary) -> str:
    """The summary as JSON (``cosim run --json``)."""
    return json.dumps(summary.__dict__, indent=2)
