"""The SPH gas solver of the seed paper, §2–3: :class:`SPHSolver`.

One right-hand-side evaluation ("stage") runs, in this order: the smoothing-length effect (24),
the ghost effects (mirror particles), the pair list with W and dW/dx (a cell-list search, reused
while the neighbourhoods hold: :mod:`fluid.verlet_list`), the density model (10)/(14)/(13), the
ideal-gas equation of state, the pressure terms of (21)–(22), then every rate effect (artificial
viscosity (17)–(19), viscous stress (15)–(16), wall repulsion (27), ...).  Each of these is a
single compiled call; the Python loop around them counts the evaluations and the wall time of
each component.  When the artificial viscosity is the first rate effect it shares the pressure
term's pass over the pairs: one call, counted for both, timed jointly as
``"pressure+artificial_viscosity"``.  With the usual components (variable h, mirror ghosts,
summation density, the artificial viscosity first) the serial solver makes the whole particle set
and that pass in one compiled call (:mod:`fluid.fused_stage`), the same kernels in the same
order, counted for each and timed jointly.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any, Callable

import numpy as np

from .compiled import cfl_step, pressure_force, wall_interpolation
from .config import PAIR_SMOOTHING, SELF_PAIR_H, FluidConfig
from .conservative_step import StageRecord
from .density import DENSITY_MODELS
from .effects import EFFECTS, ArtificialViscosity
from .energy import ENERGY_EQUATIONS
from .failure import ARITHMETIC_FAULTS, SimulationError, arithmetic_fault, failure_message
from .fused_stage import FusedStage
from .initial import place_particles
from .integrators import INTEGRATORS
from .kernels import KERNELS
from .params import ConfigError
from .step_limits import LIMIT_NAMES, check_step, wall_approach_limit
from .verlet_list import VerletPairList
from .wall_pressure import WALL_PRESSURES
from .walls import WallPath
from .workspace import InitialSetup, Workspace

SIDES = ("left", "right")


class SPHSolver:
    """SPH solver for a 1D gas tube between two walls.

    Parameters
    ----------
    config : FluidConfig

    Notes
    -----
    Time step.  The CFL condition (26), dt = courant * min_i h_i / s_i, uses as signal speed s_i
    the sound speed c_i, raised by the artificial viscosity to c_i (1 + 0.6 a) + 0.6 b
    max_j |phi_ij| (Monaghan 1992) and by the viscous stress and heat conduction by their
    diffusion rates; the forces on single particles (body force, wall repulsion) and a wall's
    approach limit the step by their own factor, ``force_step_factor``, and a falling internal
    energy by ``energy_step_factor`` (:func:`fluid.step_kernels.time_step`).
    The particle speed |v_i| is not added: the method is Lagrangian, so advection does not limit
    the step; only relative motion does, and it enters through phi_ij.  Each ``advance`` lands
    exactly on its ``t_end`` (the last two sub-steps share the remainder when one would be tiny).
    """

    def __init__(self, config: FluidConfig) -> None:
        if not isinstance(config, FluidConfig):
            raise ConfigError(
                f"config = {config!r}: allowed is a FluidConfig (use FluidConfig.from_mapping for plain data)"
            )
        self.config = config
        init = place_particles(config.regions, config.n_particles, config.spacing, config.gamma)
        n = init["x"].size
        kernel = KERNELS[config.kernel]
        self._density = DENSITY_MODELS[config.density]({})
        self._integrator = INTEGRATORS[config.integrator]({})
        self._own_share = ENERGY_EQUATIONS[config.energy_equation]({}).OWN_SHARE
        self._wall_pressure = WALL_PRESSURES[config.wall_pressure]({})
        self._rates_current = False  # whether the rate arrays are those of the current state
        self._particle_set_current = True  # whether the ghosts and pairs are
        ws = Workspace(n, ghost_capacity=64)
        ws.kernel_id = kernel.KERNEL_ID
        ws.support = kernel.SUPPORT
        ws.pair_h_id = PAIR_SMOOTHING[config.pair_h]
        ws.x[:n] = init["x"]
        ws.v[:n] = init["u"]
        ws.e[:n] = init["e"]
        ws.m[:n] = init["m"]
        ws.rho[:n] = init["rho"]
        ws.h[:n] = config.h_factor * init["dx"]
        ws.h0 = ws.h[:n].copy()
        ws.rho0 = init["rho"].copy()
        ws.pairs = VerletPairList(n, 2 * n, threads=config.threads)  # grown to 1.25x as needed
        if config.threads > 1:
            from .parallel import ParallelKernels  # noqa: PLC0415 - imports numba

            ws.kernels, ws.parallel = ParallelKernels(config.threads, ws), True
        self._ws = ws
        self._gamma = config.gamma
        self._moving = (config.left_wall == "moving", config.right_wall == "moving")
        self._x_wall_initial = (config.x_left, config.x_right)
        ws.wall_x[:] = self._x_wall_initial
        sound = np.sqrt(config.gamma * np.array([r.p / r.rho for r in config.regions]))
        setup = InitialSetup(
            wall_spacing=(float(init["dx"][0]), float(init["dx"][-1])), sound_speed_max=float(sound.max())
        )
        effects = [EFFECTS[name](params, setup) for name, params in config.effects.items()]
        self._phase = {
            phase: [(name, eff) for name, eff in zip(config.effects, effects) if eff.PHASE == phase]
            for phase in ("smoothing", "ghosts", "rates")
        }
        self._force_limited = any(eff.FORCE_LIMITED for eff in effects)
        # (26) over the pair's own smoothing scale: h_ii = h_i / 2 with (25) as printed
        self._courant = config.courant * SELF_PAIR_H[config.pair_h]
        # The artificial viscosity shares the pressure term's pass over the pairs when nothing is
        # evaluated between them (a later effect may read or raise the signal speed it sets).
        rates = self._phase["rates"]
        first = rates[0][1] if rates else None
        self._fused_viscosity = first if isinstance(first, ArtificialViscosity) else None
        self._separate_rates = rates[1:] if self._fused_viscosity is not None else rates
        self._fused_stage = FusedStage.of(self._phase, self._density, ws.parallel, self._own_share, config.gamma)
        self.t = 0.0
        self.steps = 0
        self._evaluations: dict[str, int] = {}
        self._seconds: dict[str, float] = {}
        self._wall_work = np.zeros(2)
        self._wall_impulse = np.zeros(2)
        self._wall_pressure_work = np.zeros(2)
        self._wall_pressure_impulse = np.zeros(2)
        self._start = {k: np.empty(n) for k in ("x", "v", "e", "rho")}
        self._stage_record = StageRecord(len(self._integrator.stages), n) if config.conservative_energy_step else None
        self._weights = np.array(self._integrator.WEIGHTS)
        self._refresh()
        # the reference of the collapse test: the CFL step (26) of the initial state, from the
        # sound speeds and the effects' signal floors (no rate evaluation, so no component is
        # counted for it); a cold gas under gravity is limited by the free fall, not by c
        signal = ws.signal[:n].copy()
        force_signal = np.zeros(n)
        for _, effect in rates:
            np.maximum(signal, effect.signal_floor(ws.h[:n]), out=signal)
            np.maximum(force_signal, effect.force_signal_floor(ws.h[:n]), out=force_signal)
        self._initial_step = min(
            cfl_step(ws.h[:n], signal, n, self._courant), cfl_step(ws.h[:n], force_signal, n, config.force_step_factor)
        )
        self._wall_pressure.calibrate(ws)
        self._smallest_step = math.inf  # the smallest step limit met so far (before landing)

    # ------------------------------------------------------------------ evaluation
    def _timed(self, name: str, fn: Callable[..., object], *args: Any) -> None:
        start = time.perf_counter()
        fn(*args)
        self._seconds[name] = self._seconds.get(name, 0.0) + time.perf_counter() - start
        self._evaluations[name] = self._evaluations.get(name, 0) + 1

    def _timed_together(self, names: tuple[str, ...], fn: Callable[..., object], *args: Any) -> None:
        """Time a fused evaluation of several components: each counts one evaluation, their
        time is recorded jointly under ``"a+b"`` (it cannot be split)."""
        start = time.perf_counter()
        fn(*args)
        key = "+".join(names)
        self._seconds[key] = self._seconds.get(key, 0.0) + time.perf_counter() - start
        for name in names:
            self._evaluations[name] = self._evaluations.get(name, 0) + 1

    def _particle_set(self, smoothing: bool = True) -> None:
        """Smoothing lengths, ghosts, pair list, density and pressure at the current walls.

        ``smoothing=False`` keeps h: the ghosts and pairs of a restored state (whose h were set
        from the density before it)."""
        ws = self._ws
        if smoothing:
            for name, eff in self._phase["smoothing"]:
                self._timed(name, eff.apply, ws)
        ws.n_total = ws.n_real
        for name, eff in self._phase["ghosts"]:
            self._timed(name, eff.apply, ws)
        self._timed(
            "neighbour_search",
            ws.pairs.build,
            ws.x,
            ws.h,
            ws.n_total,
            ws.n_real,
            ws.kernel_id,
            ws.support,
            ws.pair_h_id,
        )
        self._timed("density", self._density.compute, ws)
        ws.kernels.equation_of_state(
            ws.rho, ws.e, self._gamma, ws.ghost_src, ws.n_real, ws.n_total, ws.p, ws.c, ws.signal, ws.p_over_rho2
        )

    def _rates(self) -> None:
        """Rates of every term of (20)–(23) at the current state (after :meth:`_particle_set`)."""
        ws = self._ws
        p = ws.pairs
        av = self._fused_viscosity
        if av is None:
            self._timed(
                "pressure",
                pressure_force,
                ws.acc,
                ws.dedt,
                ws.m,
                ws.v,
                ws.p_over_rho2,
                self._own_share,
                ws.n_real,
                p.i,
                p.j,
                p.gw,
                p.count,
                ws.ghost_side,
                ws.wall_force,
                ws.wall_power,
                p.ea,
                p.eb,
            )
        else:
            name = self._phase["rates"][0][0]
            self._timed_together(
                ("pressure", name),
                ws.kernels.pressure_and_artificial_viscosity,
                ws.acc,
                ws.dedt,
                ws.signal,
                ws.m,
                ws.v,
                ws.rho,
                ws.c,
                ws.h,
                ws.p_over_rho2,
                self._own_share,
                ws.n_real,
                p.i,
                p.j,
                p.dx,
                p.gw,
                p.count,
                ws.pair_h_id,
                av.a,
                av.b,
                av.phi_factor,
                ws.ghost_side,
                ws.wall_force,
                ws.wall_power,
                p.ea,
                p.eb,
            )
        self._other_rates()

    def _other_rates(self) -> None:
        """The rate terms after the pressure and the artificial viscosity fused with it."""
        ws = self._ws
        if self._force_limited:  # raised by the effects that set it, below
            ws.force_signal[: ws.n_real] = 0.0
        if self._density.INTEGRATED:  # reads and writes nothing of the other rate terms
            self._timed("density_rate", self._density.rate, ws)
        for name, eff in self._separate_rates:
            self._timed(name, eff.apply, ws)

    def _current_rates(self) -> None:
        """Rates at the current state, for outputs that read them (evaluated once per state)."""
        self._current_particle_set()
        if not self._rates_current:
            self._rates()
            self._rates_current = True

    def _current_particle_set(self) -> None:
        """Ghosts and pairs of the current state, for outputs that read them (after a restore)."""
        if not self._particle_set_current:
            self._particle_set(smoothing=False)
            self._particle_set_current = True

    def _set_walls(self, t: float, paths: Sequence[WallPath | None]) -> None:
        ws = self._ws
        for side, path in enumerate(paths):
            if path is not None:  # a moving wall's (advance refuses a path for a fixed one)
                ws.wall_x[side], ws.wall_v[side] = path.at(t)

    def _refresh(self) -> None:
        """Make density, pressure and ghosts consistent with the current positions."""
        self._particle_set()

    # ------------------------------------------------------------------ time stepping
    def advance(self, t_end: float, left: WallPath | None = None, right: WallPath | None = None) -> int:
        """Integrate from the current time to exactly ``t_end`` in CFL sub-steps.

        Parameters
        ----------
        t_end : float
            End time (>= the current time).
        left, right : WallPath, optional
            Motion of a ``"moving"`` wall over [t, t_end] (required for a moving wall, refused
            for a fixed one).

        Returns
        -------
        int
            Number of sub-steps taken.
        """
        paths = (left, right)
        if isinstance(t_end, bool) or not isinstance(t_end, (int, float)) or not math.isfinite(t_end) or t_end < self.t:
            raise ConfigError(f"t_end = {t_end!r}: allowed is a finite number >= the current time {self.t!r}")
        slack = 1e-12 * max(1.0, abs(t_end))
        for side, path in enumerate(paths):
            name = SIDES[side]
            if not self._moving[side]:
                if path is not None:
                    raise ConfigError(f"{name} = {path!r}: the {name} wall is 'fixed'; allowed is None")
                continue
            if not isinstance(path, WallPath):
                raise ConfigError(
                    f"{name} = {path!r}: the {name} wall is 'moving'; allowed is a WallPath covering [t, t_end]"
                )
            if path.t0 > self.t + slack or path.t1 < t_end - slack:
                raise ConfigError(f"{name} = {path!r}: allowed is a WallPath covering [{self.t!r}, {t_end!r}]")
        ws = self._ws
        if ws.parallel:
            ws.kernels.use_threads()
        n = ws.n_real
        config = self.config
        stages = self._integrator.stages
        last_stage = len(stages) - 1
        integrate_rho = self._density.INTEGRATED
        start = self._start
        smallest = config.min_step_fraction * self._initial_step
        record = self._stage_record
        # the fastest a wall moves into the gas over this advance (towards +x for the left)
        closing = [0.0, 0.0]
        for side, path in enumerate(paths):
            if path is not None:
                low, high = path.velocity_range()
                closing[side] = high if side == 0 else -low
        taken = 0
        while self.t < t_end:
            if taken >= config.max_substeps:
                raise SimulationError(
                    f"max_substeps = {config.max_substeps} reached at t = {self.t!r} before t_end = {t_end!r}"
                )
            t0 = self.t
            dt = 0.0
            last = False
            for k, (alpha, beta, c, b) in enumerate(stages):
                self._set_walls(t0 + c * dt, paths)
                self._evaluate_stage(t0 + c * dt)
                if record is not None:
                    record.keep(k, ws)
                if k == 0:
                    dt, limiting, code = ws.kernels.time_step(
                        ws.h,
                        ws.signal,
                        ws.force_signal,
                        self._force_limited,
                        ws.e,
                        ws.dedt,
                        n,
                        self._courant,
                        config.force_step_factor,
                        config.energy_step_factor,
                    )
                    dt, limiting, limit = wall_approach_limit(
                        ws, dt, limiting, LIMIT_NAMES[code], closing, config.force_step_factor, t0, self._failure
                    )
                    check_step(
                        dt, smallest, self._initial_step, config.min_step_fraction, t0, limiting, limit, self._failure
                    )
                    self._smallest_step = min(self._smallest_step, dt)
                    remaining = t_end - t0
                    if dt >= remaining:
                        dt, last = remaining, True
                    elif 2.0 * dt > remaining:
                        dt = 0.5 * remaining
                self._accumulate_pressure_work(b * dt)
                bad = ws.kernels.rk_stage(
                    alpha,
                    beta * dt,
                    n,
                    start["x"],
                    start["v"],
                    start["e"],
                    start["rho"],
                    ws.x,
                    ws.v,
                    ws.e,
                    ws.rho,
                    ws.acc,
                    ws.dedt,
                    ws.drho,
                    integrate_rho,
                    k == 0,
                    b * dt,
                    ws.wall_force,
                    ws.wall_power,
                    self._wall_impulse,
                    self._wall_work,
                    k == last_stage,
                    record is None,
                )
            if record is not None and bad < 0:
                bad = record.conserve(self._weights, dt, start["v"], ws, self._wall_work)
            if bad >= 0:
                raise SimulationError(
                    self._failure(
                        f"step {self.steps + 1} (dt = {dt:.4g} s) left a state that is not physical", t0 + dt, bad
                    )
                )
            self.t = t_end if last else t0 + dt
            self.steps += 1
            taken += 1
        self._set_walls(self.t, paths)
        self._refresh()
        self._rates_current = False
        self._particle_set_current = True
        return taken

    def _evaluate_stage(self, t: float) -> None:
        """Particle set and rates; an arithmetic fault in a kernel becomes a SimulationError."""
        try:
            fused = self._fused_stage
            if fused is not None and fused.evaluate(self._ws, self._evaluations, self._seconds):
                self._other_rates()
            else:
                self._particle_set()
                self._rates()
        except ARITHMETIC_FAULTS as exc:
            raise arithmetic_fault(exc, self._ws, t, self._failure) from exc

    def _failure(self, what: str, t: float, particle: int, by_energy: bool = False) -> str:
        return failure_message(self._ws, t, particle, what, self.config.energy_equation, by_energy)

    def _accumulate_pressure_work(self, weight_dt: float) -> None:
        """Add a moving wall's stage pressure p_wall and p_wall v_wall, times the stage's weight
        (the wall's own impulse and work are added by ``rk_stage``); the stage's rates are
        current, so the wall-force estimate reads them. The stages' weighted sum over a sub-step
        is the time integrator's quadrature of the wall pressure over it."""
        ws = self._ws
        for side in range(2):
            if self._moving[side]:
                pressure = self._wall_pressure.value(ws, side)
                self._wall_pressure_impulse[side] += weight_dt * pressure
                if ws.wall_v[side] != 0.0:
                    sign = 1.0 if side == 0 else -1.0
                    self._wall_pressure_work[side] += weight_dt * sign * ws.wall_v[side] * pressure

    # ------------------------------------------------------------------ outputs
    def _side(self, side: str) -> int:
        if side not in SIDES:
            raise ConfigError(f"side = {side!r}: allowed are {list(SIDES)}")
        return SIDES.index(side)

    def wall_pressure(self, side: str) -> float:
        """Pressure on a wall [Pa] by the configured estimate (:mod:`fluid.wall_pressure`)."""
        k = self._side(side)
        if self._wall_pressure.NEEDS_RATES:
            self._current_rates()
        elif self._wall_pressure.NEEDS_PAIRS:
            self._current_particle_set()
        return self._wall_pressure.value(self._ws, k)

    def wall_density(self, side: str) -> float:
        """Gas density at a wall [kg/m3]: the linear MLS fit of the real particles' density
        extrapolated to it, limited to the fitted densities (as the ``mls_limited`` pressure)."""
        k = self._side(side)
        ws = self._ws
        return float(
            wall_interpolation(
                ws.rho, ws.x, ws.m, ws.rho, ws.h, ws.n_real, ws.wall_x[k], ws.kernel_id, ws.support, True
            )
        )

    def wall_pressure_impulse(self, side: str) -> float:
        """The wall pressure integrated over time since the start [Pa s], on a moving wall (the
        time integrator's quadrature over every stage); 0 on a fixed wall."""
        return float(self._wall_pressure_impulse[self._side(side)])

    def wall_position(self, side: str) -> tuple[float, float]:
        """Current ``(x, v)`` of a wall."""
        k = self._side(side)
        return float(self._ws.wall_x[k]), float(self._ws.wall_v[k])

    def fields(self) -> dict:
        """Copies of the real particles' x, rho, u, p, e, h, m."""
        ws, n = self._ws, self._ws.n_real
        return {
            "x": ws.x[:n].copy(),
            "rho": ws.rho[:n].copy(),
            "u": ws.v[:n].copy(),
            "p": ws.p[:n].copy(),
            "e": ws.e[:n].copy(),
            "h": ws.h[:n].copy(),
            "m": ws.m[:n].copy(),
        }

    def diagnostics(self) -> dict:
        """Conserved sums, extrema, step count, wall exchanges and per-component evaluations.

        ``particles_outside`` counts the real particles at or beyond a wall (the moving one
        included) and ``max_penetration`` [m] is the largest depth beyond one (0 when none):
        impermeability at any time, not only at snapshots.  ``initial_step`` and
        ``smallest_step`` [s] are the CFL step of the initial state and the smallest step limit
        met so far (the collapse test of ``min_step_fraction`` compares them).

        ``wall_work_*`` / ``wall_impulse_*`` are the energy and momentum [J/m^2, N s/m^2] the
        wall actually gave the fluid (ghost interactions and repulsion), so that
        total_energy(t) - total_energy(0) = wall_work_left + wall_work_right up to time
        integration error; ``wall_pressure_work_*`` is the integral of the MLS wall pressure
        times the wall velocity (the interface view a co-simulation master sees), and
        ``wall_pressure_impulse_*`` [Pa s] the integral of that wall pressure over time, on a
        moving wall (0 on a fixed one): the impulse per unit area the reported pressure delivered.
        """
        ws, n = self._ws, self._ws.n_real
        m, v, e = ws.m[:n], ws.v[:n], ws.e[:n]
        kinetic = float(0.5 * np.sum(m * v * v))
        internal = float(np.sum(m * e))
        x = ws.x[:n]
        outside = int(np.sum(x <= ws.wall_x[0]) + np.sum(x >= ws.wall_x[1]))
        # how far the worst particle is beyond a wall (0 while every particle is inside)
        penetration = max(0.0, float(ws.wall_x[0] - x.min()), float(x.max() - ws.wall_x[1]))
        out = {
            "t": self.t,
            "mass": float(m.sum()),
            "momentum": float(np.sum(m * v)),
            "kinetic": kinetic,
            "internal": internal,
            "total_energy": kinetic + internal,
            "min_rho": float(ws.rho[:n].min()),
            "min_p": float(ws.p[:n].min()),
            "min_e": float(e.min()),
            "steps": self.steps,
            "initial_step": self._initial_step,
            "smallest_step": self._smallest_step,
            "particles_outside": outside,
            "max_penetration": penetration,
            "n_particles": n,
            "n_ghosts": ws.n_total - n,
            "evaluations": dict(self._evaluations),
            "seconds": dict(self._seconds),
        }
        for phase in self._phase.values():  # energies an effect adds, e.g. a body force's potential
            for _, effect in phase:
                out.update(effect.energy(ws))
        for k, side in enumerate(SIDES):
            out[f"wall_work_{side}"] = float(self._wall_work[k])
            out[f"wall_impulse_{side}"] = float(self._wall_impulse[k])
            out[f"wall_pressure_work_{side}"] = float(self._wall_pressure_work[k])
            out[f"wall_pressure_impulse_{side}"] = float(self._wall_pressure_impulse[k])
        return out

    # ------------------------------------------------------------------ state
    def save_state(self) -> dict:
        """Deep copy of everything that affects later results (and of the counters)."""
        ws, n = self._ws, self._ws.n_real
        return {
            "arrays": {k: getattr(ws, k)[:n].copy() for k in ("x", "v", "e", "rho", "h", "p", "c")},
            "t": self.t,
            "steps": self.steps,
            "smallest_step": self._smallest_step,
            "wall_x": ws.wall_x.copy(),
            "wall_v": ws.wall_v.copy(),
            "wall_work": self._wall_work.copy(),
            "wall_impulse": self._wall_impulse.copy(),
            "wall_pressure_work": self._wall_pressure_work.copy(),
            "wall_pressure_impulse": self._wall_pressure_impulse.copy(),
            "evaluations": dict(self._evaluations),
            "seconds": dict(self._seconds),
        }

    def restore_state(self, state: dict) -> None:
        """Return to a state from :meth:`save_state`; the next advance repeats bit for bit."""
        ws, n = self._ws, self._ws.n_real
        for k, values in state["arrays"].items():
            if values.shape != (n,):
                raise ConfigError(
                    f"state['arrays'][{k!r}] has shape {values.shape}: allowed is ({n},), a state of this solver"
                )
            getattr(ws, k)[:n] = values
        self.t = state["t"]
        self.steps = state["steps"]
        self._smallest_step = state["smallest_step"]
        ws.wall_x[:] = state["wall_x"]
        ws.wall_v[:] = state["wall_v"]
        self._wall_work[:] = state["wall_work"]
        self._wall_impulse[:] = state["wall_impulse"]
        self._wall_pressure_work[:] = state["wall_pressure_work"]
        self._wall_pressure_impulse[:] = state["wall_pressure_impulse"]
        self._evaluations = dict(state["evaluations"])
        self._seconds = dict(state["seconds"])
        self._rates_current = False
        self._particle_set_current = False
        # No re-evaluation here: the next stage rebuilds ghosts and pairs, and an output that
        # reads them rebuilds them first, without the smoothing phase (it would change h).
