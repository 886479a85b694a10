"""``fsi_fluid``: the SPH gas of :mod:`fluid` as an FMI 2.0 co-simulation FMU.

A thin adapter (no physics here): the ``config`` parameter (JSON) goes to
:meth:`fluid.FluidConfig.from_mapping`; ``doStep`` calls :meth:`fluid.SPHSolver.advance`, which
sub-cycles with its own CFL steps (paper eq. 26) and lands exactly on the step's end.

Wall motion (the contract with the master)
------------------------------------------
The inputs are the moving wall's displacement q from its configured position and its velocity,
*at the end* of the coming step.  Over ``doStep(t_n, h)`` the wall moves from the inputs of the
previous communication point (for the first step: the values at ``fmi2ExitInitializationMode``)
to the current inputs: each linearly in t (``wall_motion = "linear"``) or along the cubic Hermite
through both positions and velocities (``"hermite"``).  The configuration may have one moving
wall (driven by the inputs) or none (the inputs then have no effect and ``wall_pressure`` is the
left wall's).  ``mean_wall_pressure`` is the mean of the wall pressure over the last step, the
solver's quadrature over its sub-steps (:meth:`fluid.SPHSolver.wall_pressure_impulse`): the impulse
the gas gave the wall, which the end value alone cannot tell when the pressure jumps inside the
step.  ``canInterpolateInputs`` is false: pythonfmu 0.7 answers
fmi2SetRealInputDerivatives with fmi2Error.

Initialization: the outputs are those of the gas the ``config`` parameter describes from
fmi2EnterInitializationMode on (read in initialization mode, the solver is built from the
parameters set so far, and built again only when ``config`` changes), so a master that settles its
connections before the first step reads the gas's wall pressure, not 0.

Time: the solver's clock starts at 0 at the FMI start time.  Snapshots: see :mod:`fmus.snapshots`
(the FMU cuts its integration at each requested time, so snapshots hold exactly those times).

Cost report: the String output ``component_costs`` is the JSON of the solver's per-component
``evaluations`` and ``seconds`` (:meth:`fluid.SPHSolver.diagnostics`) spent in the communication
steps, computed when it is read.  The initial particle set is left out: it is also where the
process loads the compiled kernels (~0.5 s once), which would swamp a short run.  A restored state
takes the solver's counters back with it, so the adapter keeps the work of every abandoned branch
(rolled-back iterations) and adds it: the report is the work actually done.

State saving is complete: :meth:`fluid.SPHSolver.save_state` (particle arrays, time, counters, wall
state and works), the wall inputs of the last communication point, the snapshots taken so far and
every variable's value.
"""

from __future__ import annotations

from typing import Any

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

from fluid import FluidConfig, SimulationError, SPHSolver
from fmus.adapter_support import (
    TIME_TOLERANCE,
    WALL_PATHS,
    Costs,
    FluidStateSaving,
    SetupExperiment,
    SolverFromConfig,
    checked_wall_inputs,
    configured,
    fmi_call,
    register_interface,
    reject,
    step_call,
    stored_variables,
)
from fmus.snapshots import Snapshot, SnapshotFile, SnapshotTaking
from fmus.specs import FLUID


class FsiFluid(FluidStateSaving, SolverFromConfig, SnapshotTaking, SetupExperiment, Fmi2Slave):
    """FMI 2.0 co-simulation slave of :mod:`fluid` (interface: :data:`fmus.specs.FLUID`)."""

    STORED_VARIABLES = stored_variables(FLUID)

    _solver: SPHSolver | None

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.modelName = FLUID.name
        self.description = FLUID.description
        register_interface(self, FLUID)
        self._start_time = 0.0
        self._solver = None
        self._solver_config: str | None = None  # the config parameter the solver was built from
        self._side = "left"
        self._moving = False
        self._wall_initial_x = 0.0
        self._wall_start = (0.0, 0.0)  # (q, v) at the current communication point
        self._snapshot_times: tuple[float, ...] = ()
        self._snapshots: dict[int, Snapshot] = {}
        self._file: SnapshotFile | None = None
        # added to the solver's counters: minus the initial particle set, plus abandoned branches
        self._cost_offset: Costs = {"evaluations": {}, "seconds": {}}

    @fmi_call()
    def exit_initialization_mode(self) -> None:
        self._initializing = False
        where = f"{FLUID.name}: fmi2ExitInitializationMode"
        self._solver_for_config("fmi2ExitInitializationMode")
        self._wall_start = checked_wall_inputs(self, where)
        if self._moving and self._wall_start[0] != 0.0:
            self.log(
                f"{where}: wall_displacement = {self._wall_start[0]!r} at the start time: the wall "
                "starts at its configured position and reaches it over the first step",
                Fmi2Status.warning,
                "logStatusWarning",
            )
        self._open_snapshots(where)
        self._publish()

    def _build_solver(self, call: str) -> None:
        where = f"{FLUID.name}: {call}"
        config = configured(self, FLUID, FluidConfig, "fluid.FluidConfig", call)
        moving = [side for side in ("left", "right") if getattr(config, f"{side}_wall") == "moving"]
        if len(moving) > 1:
            reject(
                self,
                f"{where}: parameter config has left_wall = right_wall = 'moving': allowed is at "
                "most one moving wall (the FMU has one pair of wall inputs)",
            )
        self._moving = bool(moving)
        self._side = moving[0] if moving else "left"
        self._solver = SPHSolver(config)
        self._wall_initial_x = config.x_left if self._side == "left" else config.x_right

    @fmi_call(failed=False)
    def do_step(self, current_time: float, step_size: float) -> bool:
        wall_end, t_start, t_end = step_call(self, FLUID.name, current_time, step_size, TIME_TOLERANCE)
        solver = self._solver
        assert solver is not None  # step_call rejects a step before the solver is built
        path = None
        if self._moving:
            x0 = self._wall_initial_x + self._wall_start[0]
            x1 = self._wall_initial_x + wall_end[0]
            path = WALL_PATHS[self.wall_motion](t_start, t_end, x0, x1, self._wall_start[1], wall_end[1])
        walls = {self._side: path} if self._moving else {}
        impulse = solver.wall_pressure_impulse(self._side)
        try:
            for stop in self._stops_within(t_start, t_end):
                solver.advance(stop, **walls)
                self._take_due_snapshots()
        except SimulationError as exc:
            reject(self, f"{FLUID.name}: fmi2DoStep from t = {current_time!r}: {exc}")
        self._wall_start = wall_end
        self._publish()
        if self._moving and t_end > t_start:
            self.mean_wall_pressure = (solver.wall_pressure_impulse(self._side) - impulse) / (t_end - t_start)
        return True

    def _publish(self) -> None:
        solver = self._solver
        assert solver is not None, "the outputs are published from a built solver"
        d = solver.diagnostics()
        self.wall_pressure = solver.wall_pressure(self._side)
        self.mean_wall_pressure = self.wall_pressure  # a step's mean replaces it after doStep
        self.wall_density = solver.wall_density(self._side)
        self.total_energy = d["total_energy"]
        self.mass = d["mass"]
        self.momentum = d["momentum"]
        self.min_density = d["min_rho"]
        self.min_pressure = d["min_p"]
        self.min_energy = d["min_e"]
        self.steps = int(d["steps"])
        self.particles_outside = float(d["particles_outside"])
        self.max_penetration = d["max_penetration"]
        self.wall_work = d[f"wall_work_{self._side}"]
