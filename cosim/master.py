"""The master: instantiate the planned FMUs, initialise the interface, step on the tick grid, record.

Run sequence (:func:`run`):

1. refuse to overwrite an existing results file; build the plan (:mod:`cosim.plan`) — every
   scenario/FMU mismatch and every missing capability stops here, before anything runs;
2. instantiate (FMU debug logging as ``output.fmu_log`` says), set up the experiment (start time,
   stop time ``t_end``, the structure's tolerance) as FMPy does, enter initialisation, set parameters;
   exit the fluid's initialisation and read its wall pressure ``p_0``; give the structure the force
   ``F(p_0)``, exit its initialisation and read ``q_0, v_0, a_0``; give the fluid the wall state
   ``(q_0, v_0)``: coupling inputs at the start come from the FMUs' initial outputs;
3. for ``n = 0 .. N-1``: ``strategy.step(system, n)`` advances both sides to
   ``t_{n+1} = t_start + (n+1) H`` (integer ticks, the last exactly ``t_end``: :mod:`cosim.time_grid`),
   the step is committed, the divergence guard
   checks it, the interface and energy rows are buffered;
4. always — complete, failed or interrupted — terminate and free the FMUs, merge the fluid's
   snapshots, write the attributes and close the file with ``complete`` and the reason.
"""

from __future__ import annotations

import logging
import math
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from tqdm import tqdm

from . import costs, coupling_error, interrupts, run_report, step_control
from .coupled import CoupledSystem, Side
from .errors import CosimError
from .fmi.logs import FMULogFile
from .guard import BALANCE_EVERY, DivergenceGuard
from .plan import RunPlan, build_plan, initial_wall_problem, results_size
from .results import ENERGY, ENERGY_DERIVED, INTERFACE, STRUCTURE_ENERGY, ResultsIOError, ResultsTarget, ResultsWriter
from .scenario import Scenario
from .snapshots import merge_snapshots
from .strategies import Requirements

log = logging.getLogger(__name__)


#: called after every committed coupling step with the steps done and the coupled system
StepCallback = Callable[[int, CoupledSystem], None]


def default_results_path(scenario: Scenario) -> Path:
    """``output.file``, else ``results/<scenario file stem>.h5`` (the scenario's name without a file)."""
    if scenario.output.file is not None:
        return Path(scenario.output.file)
    stem = scenario.path.stem if scenario.path is not None else Path(scenario.name).stem
    return Path("results") / f"{stem}.h5"


def run(
    scenario: Scenario,
    output: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    progress: bool = True,
    fluid_fmu: str | os.PathLike[str] | None = None,
    extra_parameters: Mapping[str, Mapping[str, Any]] | None = None,
    on_step: StepCallback | None = None,
) -> run_report.RunSummary:
    """Run a resolved scenario; return its summary. Raises :class:`CosimError` on failure (the
    results file is then left flagged incomplete) and re-raises ``KeyboardInterrupt``.

    Nothing is written before every check has passed: the output path and its lock
    (:class:`~cosim.results.ResultsTarget`), the plan against the FMUs and this machine's
    memory, the free space for the results. The run writes a temporary file beside the target and
    :meth:`ResultsWriter.finish` moves it onto the target when the run ends, however it ends.

    SIGINT and SIGTERM (main thread) are deferred while the run lasts (:mod:`cosim.interrupts`):
    the run stops at the next FMI call or step, terminates and frees its FMUs, merges the
    snapshots, closes the file with reason ``interrupted (SIG...) at t = ...``, removes its
    temporary files and raises :class:`cosim.interrupts.Interrupted`.
    """
    path = Path(output) if output is not None else default_results_path(scenario)
    with interrupts.deferred() as stop:
        target = ResultsTarget(path, overwrite)
        snapshot_dir = plan = None
        try:
            snapshot_dir = Path(tempfile.mkdtemp(prefix="cosim-snapshots-"))
            plan = build_plan(scenario, fluid_fmu, snapshot_dir / "snapshots.h5", extra_parameters)
            for side in plan.sides:
                log.info("plan: %s", side.describe())
            for note in plan.notes:
                log.info("plan note: %s", note)
            target.check_space(results_size(plan))
            writer = ResultsWriter(target, flush_seconds=scenario.output.flush_seconds)
            log.info("results: %s (written as %s until the run ends)", path, target.partial.name)
            runner = _Runner(plan, writer, progress, on_step, stop)
            runner.run()
            return runner.summary
        finally:
            if plan is not None:
                plan.close()
            if snapshot_dir is not None:
                shutil.rmtree(snapshot_dir, ignore_errors=True)
            target.release()


class _Runner:
    def __init__(
        self,
        plan: RunPlan,
        writer: ResultsWriter,
        progress: bool,
        on_step: StepCallback | None,
        stop: interrupts.Deferral | None = None,
    ) -> None:
        self.plan, self.writer, self.progress, self.on_step = plan, writer, progress, on_step
        self.stop = stop or interrupts.Deferral()  #: polled between FMI calls and steps
        self.instances = {}
        self.sides = {}
        self.steps_done = 0
        self.guard = None  # the run's DivergenceGuard, once the loop starts
        self.summary = None
        self.fmu_log = None  # the run's FMU log file, when FMU logging is on
        self.coupling_error = None  # the run's coupling_error.RunEstimate, once the loop starts
        self.adaptive = None  # the run's step_control.AdaptiveRun with coupling.step_control

    def run(self) -> None:
        plan, writer = self.plan, self.writer
        t_wall = time.perf_counter()
        complete, reason, system = False, "running", None
        try:
            choice = {"strategy_choice": plan.strategy_choice.data()} if plan.strategy_choice is not None else {}
            writer.set_attrs(
                scenario_yaml=plan.scenario.to_yaml(),
                scenario_hash=plan.scenario.digest,
                strategy=plan.strategy.name,
                steps_planned=plan.n_steps,
                **choice,
                **run_report.versions(),
            )
            system = self._instantiate_and_initialise()
            self._loop(system)
            complete, reason = True, f"finished at t = {system.time(self.steps_done):.9g} s"
        except KeyboardInterrupt as exc:
            t = system.time(self.steps_done) if system is not None else plan.scenario.timing.t0
            reason = f"interrupted ({interrupts.signal_name_of(exc)}) at t = {t:.9g} s after {self.steps_done} steps"
            if isinstance(exc, interrupts.Interrupted) and exc.landed_in:
                writer.set_attrs(interrupt_landed_in=exc.landed_in)
            raise
        except CosimError as exc:
            reason = str(exc)
            raise
        except Exception as exc:  # noqa: BLE001 - record any failure in the file, then re-raise
            reason = f"{type(exc).__name__}: {exc}"
            raise
        finally:
            self._finish(system, complete, reason, time.perf_counter() - t_wall)

    def _instantiate_and_initialise(self) -> CoupledSystem:
        plan = self.plan
        scenario = plan.scenario
        timing, interface, st = scenario.timing, scenario.interface, scenario.structure
        sides = {}
        check = self.stop.check
        self.fmu_log = FMULogFile.for_run(self.writer.path, plan.sides)
        for side in plan.sides:
            check()
            inst = side.fmu.instantiate(
                side.label, self.fmu_log.settings(side.log_categories), side.interpolated_inputs
            )
            self.instances[side.label] = inst
            inst.setup(timing.t0, timing.t1, side.tolerance)
            inst.enter_initialization()
            if side.parameters:
                inst.set_values(side.parameters)
            sides[side.label] = Side(
                inst, side.inputs, side.outputs, side.diagnostics, interpolate=bool(side.interpolated_inputs)
            )
        check()
        self.sides = sides
        structure = sides.get("structure")
        connections = interface.connections() if interface is not None else {}
        linear_hold = plan.structure.input_hold == "linear" if structure is not None else True
        has_acc = structure is not None and st.has_acceleration
        energy = plan.structure_energy
        dissipation = energy.dissipation_coefficient if energy is not None else 0.0
        system = plan.system_class(
            sides["fluid"],
            structure,
            connections,
            timing.t0,
            timing.H,
            linear_hold=linear_hold,
            has_acceleration=has_acc,
            t_end=timing.t1,
            dissipation=dissipation,
        )
        fluid = sides["fluid"]
        fluid.instance.exit_initialization()
        check()
        p0 = fluid.get_outputs()[0]
        q0 = v0 = a0 = 0.0
        f0 = system.force(p0)
        if structure is not None:
            structure.inputs[0] = f0
            structure.set_inputs()
            structure.instance.exit_initialization()
            check()
            out = structure.get_outputs()
            q0, v0 = out[0], out[1]
            a0 = out[2] if has_acc else 0.0
            problem = initial_wall_problem(
                scenario,
                q0,
                f"structure output {st.variables['displacement']} at the start (the FMU's initial displacement)",
            )
            if problem and scenario.coupling.mode.moves_wall:
                raise CosimError(f"cannot start the run: {problem}")
            fluid.inputs[0] = system.to_wall_q(q0)
            fluid.inputs[1] = system.to_wall_v(v0)
            fluid.set_inputs()
        system.initialise(p0, q0, v0, a0, f0)
        return system

    def _loop(self, system: CoupledSystem):
        plan, writer = self.plan, self.writer
        strategy = plan.strategy
        every = plan.scenario.output.record_every
        coupled = system.structure is not None
        structure_energy = self._structure_energy_meter(system)
        guard = self.guard = DivergenceGuard(plan.scenario, self.sides, plan.structure_mass, structure_energy)
        interface = writer.add_series("interface", INTERFACE)
        energy = writer.add_series("energy", ENERGY, derived=ENERGY_DERIVED)
        declared = {side.label: side.fmu.variables for side in plan.sides}  # the FMUs' units
        # the other recorded rows: (a function giving the row's values now, its series)
        diag_series = [
            (
                side.diagnostics,
                writer.add_series(
                    f"diagnostics/{label}",
                    ["time"] + side.diagnostic_names,
                    units={n: declared[label][n].unit for n in side.diagnostic_names},
                ),
            )
            for label, side in self.sides.items()
            if side.diagnostic_names
        ]
        if structure_energy is not None:
            diag_series.append((structure_energy, writer.add_series("energy/structure", STRUCTURE_ENERGY)))
        self._record(system, interface, energy, diag_series, coupled)
        guard.start(system)
        strategy.start(system)
        if coupled:
            self.coupling_error = coupling_error.RunEstimate(
                plan.scenario, plan.structure_mass, system, strategy, writer, plan.fluid_wall_path
            )
        estimate = self.coupling_error if coupled and self.coupling_error.active else None
        error_row = None
        adaptive = self._adaptive(system, estimate)
        extras_series = None
        # a strategy that iterates logs one row per evaluation (implicit: residual histories)
        iteration_log = getattr(strategy, "iteration_log", None)
        history = writer.add_series("strategy/history", strategy.history_names) if iteration_log is not None else None
        bar = _progress_bar(plan.n_steps) if self.progress else None
        n_steps, step, commit, passes = plan.n_steps, strategy.step, system.commit, guard.step_test()
        if adaptive is not None:
            n_steps = sys.maxsize  # until the grid reaches the stop time
        ticks, nan = system.grid.ticks, math.nan
        append_interface, append_energy = interface.append, energy.append
        record_all = every == 1
        done = self.steps_done
        stop = self.stop
        try:
            for n in range(n_steps):
                if stop.signum:  # a deferred SIGINT/SIGTERM: stop between two steps
                    stop.check()
                if adaptive is not None:
                    if adaptive.finished:
                        break
                    adaptive.begin_step(n)
                extras = step(system, n)
                if estimate is not None:
                    error_row = estimate.after_step(system, n)
                if adaptive is not None:
                    while adaptive.retry(n):  # rejected and rolled back: redo it, smaller
                        extras = step(system, n)
                        if estimate is not None:
                            error_row = estimate.after_step(system, n)
                    adaptive.end_step(n)
                commit()
                done = n + 1  # a local: self.steps_done is set once, below
                if not passes(system):
                    guard.diverged(system, done)
                if iteration_log:
                    history.extend(iteration_log)
                    iteration_log.clear()
                if extras:
                    if extras_series is None:
                        extras_series = writer.add_series("strategy", ["time"] + sorted(extras))
                    extras_series.append((system.time(done),) + tuple(extras[k] for k in extras_series.names[1:]))
                if record_all or done % every == 0 or done == n_steps or (adaptive and adaptive.finished):
                    t = ticks[done]
                    append_interface(
                        (
                            t,
                            system.q,
                            system.v,
                            system.a,
                            system.p,
                            system.F if coupled else nan,
                            system.q_fluid,
                            system.v_fluid,
                        )
                    )
                    append_energy((t, system.work_fluid, system.work_structure))
                    for row, series in diag_series:
                        series.append((t, *row()))
                    if estimate is not None:
                        estimate.series.append(error_row)
                if done % BALANCE_EVERY == 0:  # the guard's energy balance, and the run's other block work
                    self.steps_done = done
                    guard.check_block(system, done)
                    writer.maybe_flush()
                    if bar is not None:
                        bar.update(BALANCE_EVERY)
                    if self.on_step is not None:
                        self.on_step(done, system)
        finally:
            self.steps_done = done
            if bar is not None:
                bar.close()

    def _adaptive(self, system, estimate):
        """The run's :class:`~cosim.step_control.AdaptiveRun` (``coupling.step_control``), else None."""
        settings = self.plan.scenario.coupling.step_control
        if settings is None:
            return None
        if estimate is None and "displacement" in step_control.criteria(settings):
            raise CosimError(
                "coupling.step_control needs the coupling error estimate, which this run cannot "
                f"make: {self.coupling_error.why_not}; allowed: no coupling.step_control (a fixed step)"
            )
        state = Requirements(state_saving=True)
        cannot = [
            f"the {side.label} FMU '{side.fmu.name}' declares {side.fmu.flag_name(flag)}=\"false\""
            for side in self.plan.sides
            for flag in state.missing(side.fmu.capabilities)
        ]
        why = f"no rollback: {', '.join(cannot)}" if cannot else ""
        self.adaptive = step_control.AdaptiveRun(
            settings, system, self.plan.strategy, estimate, self.writer, self._rest_position(), why
        )
        return self.adaptive

    def _rest_position(self) -> float:
        structure = self.plan.scenario.structure
        return structure.rest_position if structure is not None else 0.0

    def _structure_energy_meter(self, system):
        """``() -> (KE, PE, D)`` of the structure now, or None when its energy is not available."""
        energy, structure = self.plan.structure_energy, system.structure
        if energy is None or structure is None or not energy.available:
            return None
        return energy.meter(structure.output_names + structure.diagnostic_names, structure.outputs, system)

    def _record(self, system, interface, energy, diag_series, coupled, n=0):
        t = system.time(n)
        force = system.F if coupled else math.nan
        interface.append((t, system.q, system.v, system.a, system.p, force, system.q_fluid, system.v_fluid))
        energy.append((t, system.work_fluid, system.work_structure))
        for row, series in diag_series:
            series.append((t, *row()))

    def _finish(self, system, complete, reason, wall_time):
        """Free the FMUs, record what the run leaves (snapshots, energy balance, effects, summary)
        and end the file with :meth:`ResultsWriter.finish`, whatever fails on the way."""
        try:
            summary = self._records(system, complete, reason, wall_time)
            complete, reason = summary.complete, summary.reason
        except BaseException as exc:
            complete, reason = False, f"{reason}; then, ending the run, {type(exc).__name__}: {exc}"
            raise
        finally:
            self.writer.finish(complete, reason)
        self.summary = summary

    def _records(self, system, complete, reason, wall_time) -> run_report.RunSummary:
        writer = self.writer
        fluid_costs = costs.read_fluid_costs(self.instances.get("fluid"))  # before terminate and free
        for inst in self.instances.values():
            try:  # an interrupted or stopped run terminates its FMUs too (the fluid closes its snapshots)
                if inst.can_terminate:
                    inst.terminate()
            except CosimError as exc:
                complete, reason = False, f"{reason}; then {exc}"
            finally:
                inst.free()
        if self.fmu_log is not None:
            self.fmu_log.close()
        n_snapshots = 0
        try:
            n_snapshots = merge_snapshots(writer, self.plan.fluid.parameters.get("snapshot_file", ""))
        except Exception as exc:  # noqa: BLE001 - a broken snapshot file must not hide the run's outcome
            reason = f"{reason}; the fluid snapshots could not be merged: {exc}"
            complete = False
        calls = {label: dict(inst.counts) for label, inst in self.instances.items()}
        balance = None
        if system is not None and system.structure is not None and not self.plan.scenario.coupling.mode.moves_wall:
            balance = {"not_available": "coupling one_way: the gas does no work on a wall that does not move"}
        elif system is not None and system.structure is not None:
            try:
                balance = run_report.record_energy_balance(writer, self.plan, self.guard)
            except Exception as exc:  # noqa: BLE001 - a failed balance must not hide the run's outcome
                balance = {"not_available": f"{type(exc).__name__}: {exc}"}
        effect_costs = costs.effects_report(self.plan.scenario, fluid_costs)
        if writer.fault is None:
            try:
                with writer.writing():
                    costs.record_effects(writer, effect_costs)
            except ResultsIOError as exc:
                complete, reason = False, f"{reason}; then {exc}"
        effects = costs.effect_names(effect_costs)
        max_displacement = run_report.max_abs_displacement(writer, self._rest_position())
        summary = run_report.RunSummary(
            results=str(writer.path),
            complete=complete,
            reason=reason,
            strategy=self.plan.strategy.name,
            steps_done=self.steps_done,
            wall_time_s=wall_time,
            fmu_calls=calls,
            # an adaptive run that finished planned the steps it took
            steps_planned=self.steps_done if self.adaptive is not None and complete else self.plan.n_steps,
            fluid_work_J=system.work_fluid if system else 0.0,
            structure_work_J=system.work_structure if system else 0.0,
            interface_energy_J=system.interface_energy if system else 0.0,
            max_abs_displacement_m=max_displacement,
            effects=effects,
            snapshots=n_snapshots,
            extras=self._extras(balance, max_displacement),
            effect_costs=effect_costs,
            warnings=self.guard.final_warnings(balance) if complete and self.guard is not None else [],
        )
        writer.set_attrs(
            wall_time_s=wall_time,
            steps_done=self.steps_done,
            fmu_calls=calls,
            effects=effects,
            summary=summary.__dict__,
            warnings=summary.warnings,
        )
        if self.coupling_error is not None:
            self.coupling_error.write_totals(writer, summary.extras["coupling_error"])
        return summary

    def _extras(self, balance, max_displacement) -> dict:
        extras = {}
        if self.coupling_error is not None:
            extras["coupling_error"] = self.coupling_error.totals(max_displacement)
        if self.adaptive is not None:
            extras["step_control"] = self.adaptive.report()
        report = getattr(self.plan.strategy, "report", None)
        if report is not None and self.steps_done:
            extras["strategy"] = report()
        if self.plan.strategy_choice is not None:
            extras["strategy_choice"] = self.plan.strategy_choice.data()
        if balance is not None:
            extras["energy_balance"] = balance
        if self.fmu_log is not None and self.fmu_log.path is not None:
            extras["fmu_log"] = {"file": str(self.fmu_log.path), "lines": self.fmu_log.lines}
        return extras


def _progress_bar(total):
    # delay: runs shorter than a few seconds show no bar; disable=None: none when stderr is no terminal
    return tqdm(total=total, unit="step", delay=3.0, leave=False, dynamic_ncols=True, disable=None)
