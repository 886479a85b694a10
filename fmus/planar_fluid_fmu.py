"""``fsi_planar_fluid``: the planar SPH gas of :mod:`fluid.planar` as an FMI 2.0 co-simulation FMU.

A thin adapter (no physics here): the ``config`` parameter (JSON) goes to
:meth:`fluid.planar.PlanarConfig.from_mapping`; ``doStep`` calls
:meth:`fluid.planar.PlanarSolver.advance`, which sub-cycles with its own CFL steps (paper
eq. 26) and lands exactly on the step's end.

Piston motion (the contract with the master, that of :mod:`fmus.fluid_fmu`)
-------------------------------------------------------------------------------
The configuration has exactly one moving wall, the piston.  The inputs are its displacement q
along its normal into the gas from its configured position, and its velocity, *at the end* of
the coming step; over ``doStep(t_n, h)`` the piston moves from the inputs of the previous
communication point (for the first step: the values at ``fmi2ExitInitializationMode``) to the
current ones, each linearly in t (``wall_motion = "linear"``) or along the cubic Hermite through
both positions and velocities (``"hermite"``).  Outputs: the piston load (``wall_force``, the
pressure integrated over its face per unit depth, :meth:`fluid.planar.PlanarSolver.wall_load`),
its mean pressure and face length, and the gas's sums per unit piston area (:data:`fmus.specs.PLANAR_FLUID`).

Initialization: as in :mod:`fmus.fluid_fmu`, the outputs are those of the gas ``config``
describes from fmi2EnterInitializationMode on.  Time: the solver's clock starts at 0 at the FMI
start time.  Snapshots as in :mod:`fmus.fluid_fmu` (:mod:`fmus.snapshots`), with the fields
:data:`fmus.snapshots.PLANAR_FIELDS`.  State saving is complete
(:meth:`fluid.planar.PlanarSolver.save_state`, the wall inputs of the last communication point,
the snapshots taken so far, every variable's value); the cost report ``component_costs`` counts rolled-back work, as in
:mod:`fmus.fluid_fmu`.
"""

from __future__ import annotations

from typing import Any

from pythonfmu import Fmi2Slave

from fluid import SimulationError
from fluid.planar import PlanarConfig, PlanarSolver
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
from fmus.snapshots import PLANAR_FIELDS, SnapshotTaking
from fmus.specs import PLANAR_FLUID

SPEC = PLANAR_FLUID


class FsiPlanarFluid(FluidStateSaving, SolverFromConfig, SnapshotTaking, SetupExperiment, Fmi2Slave):
    """FMI 2.0 co-simulation slave of :mod:`fluid.planar` (interface:
    :data:`fmus.specs.PLANAR_FLUID`)."""

    SNAPSHOT_FIELDS: tuple[str, ...] = PLANAR_FIELDS
    STORED_VARIABLES = stored_variables(SPEC)

    _solver: PlanarSolver | None

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.modelName = SPEC.name
        self.description = SPEC.description
        register_interface(self, SPEC)
        self._start_time = 0.0
        self._solver = None
        self._piston = ""
        self._wall_start = (0.0, 0.0)  # (q, v) at the current communication point
        self._cost_offset: Costs = {"evaluations": {}, "seconds": {}}

    @fmi_call()
    def exit_initialization_mode(self) -> None:
        self._initializing = False
        self._solver_for_config("fmi2ExitInitializationMode")
        where = f"{SPEC.name}: fmi2ExitInitializationMode"
        self._wall_start = checked_wall_inputs(self, where)
        self._open_snapshots(where)
        self._publish()

    def _build_solver(self, call: str) -> None:
        config = configured(self, SPEC, PlanarConfig, "fluid.planar.PlanarConfig", call)
        moving = [w.name for w in config.walls if w.motion == "moving"]
        if len(moving) != 1:
            reject(
                self,
                f"{SPEC.name}: {call}: parameter config has {len(moving)} moving walls {moving}: "
                "allowed is exactly one (the piston the wall inputs drive)",
            )
        self._piston = moving[0]
        self._solver = PlanarSolver(config)

    @fmi_call(failed=False)
    def do_step(self, current_time: float, step_size: float) -> bool:
        wall_end, t_start, t_end = step_call(self, SPEC.name, current_time, step_size, TIME_TOLERANCE)
        solver = self._solver
        assert solver is not None  # step_call rejects a step before the solver is built
        path = WALL_PATHS[self.wall_motion](
            t_start, t_end, self._wall_start[0], wall_end[0], self._wall_start[1], wall_end[1]
        )
        try:
            for stop in self._stops_within(t_start, t_end):
                solver.advance(stop, walls={self._piston: path})
                self._take_due_snapshots()
        except SimulationError as exc:
            reject(self, f"{SPEC.name}: fmi2DoStep from t = {current_time!r}: {exc}")
        self._wall_start = wall_end
        self._publish()
        return True

    def _publish(self) -> None:
        solver, piston = self._solver, self._piston
        assert solver is not None, "the outputs are published from a built solver"
        d = solver.diagnostics()
        length = solver.face_length(piston)
        normal = next(w.normal for w in solver.config.walls if w.name == piston)
        self.wall_force = solver.wall_load(piston)
        self.face_length = length
        self.wall_pressure = self.wall_force / length
        self.total_energy = d["total_energy"] / length
        self.mass = d["mass"] / length
        self.momentum = (d["momentum_x"] * normal[0] + d["momentum_y"] * normal[1]) / length
        self.min_density = d["min_rho"]
        self.min_pressure = d["min_p"]
        self.min_energy = d["min_e"]
        self.steps = int(d["steps"])
        self.particles_outside = float(d["particles_outside"])
        self.max_penetration = d["max_penetration"]
        self.wall_work = d[f"wall_work_{piston}"] / length
