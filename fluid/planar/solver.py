"""The seed paper's SPH gas dynamics (§2–3) in the plane: :class:`PlanarSolver`.

One right-hand-side evaluation ("stage") runs, in this order: the smoothing-length effect (24)
in 2D, the ghost effects (mirror particles across the walls), the pair list with W and grad W
(:mod:`fluid.planar.search`, O(N)), summation density (10), the ideal-gas equation of state,
the pressure terms of (21) with Monaghan's artificial viscosity (17)–(19) in one pass, then the
other rate effects.  Time: the SSP Runge–Kutta integrators of :mod:`fluid.integrators`, with
the step of the CFL condition (26), the energy-step criterion and the approach of a moving wall
(as in :class:`fluid.SPHSolver`), and with heat conduction its stability limit
(:func:`fluid.planar.pair_kernels.pair_rates`).  Periodic directions wrap the particles after every step.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Mapping, TypeVar

import numpy as np
import numpy.typing as npt

from ..arrays import FloatArray
from ..config import PAIR_SMOOTHING
from ..core_kernels import equation_of_state
from ..energy import ENERGY_EQUATIONS
from ..failure import ARITHMETIC_FAULTS, SimulationError, arithmetic_fault
from ..integrators import INTEGRATORS
from ..kernels import KERNELS
from ..params import ConfigError
from ..step_kernels import ENERGY_LIMIT, time_step
from ..step_limits import check_step
from ..walls import WallPath
from .config import AXES, PlanarConfig
from .effects import PLANAR_EFFECTS, PlanarSetup, PlanarWallRepulsion, pressure_pass_terms
from .failure import failure_message
from .geometry import face_lengths, perpendicular_pairs, segment_arrays
from .initial import checked_particles, lattice
from .kernels import nearest_to_wall, rk_stage, wrap_positions
from .search import PERIOD_TOO_SHORT
from .segments import drop_pairs_out_of_sight, inside_solids, solid_intruder
from .threads import CHUNKS_PER_THREAD, SerialKernels, ThreadedKernels
from .wall_load import PLANAR_WALL_PRESSURES
from .workspace import PlanarWorkspace

_STATE_ARRAYS = ("x", "y", "vx", "vy", "e", "rho", "h", "p", "c")
#: the walls' repulsion potentials (27): part of the gas's total energy
REPULSION_ENERGIES = ("repulsion_energy", "obstacle_repulsion_energy")
Result = TypeVar("Result")


class PlanarSolver:
    """SPH solver for a gas in the plane, between straight walls and/or periodic.

    Parameters
    ----------
    config : PlanarConfig
    particles : dict, optional
        Initial particle arrays ``x, y, u, v, rho, e, m`` (and optionally ``h``) replacing the
        blocks' lattices (e.g. a velocity field no block describes: Noh's implosion); h
        defaults to ``h_factor`` times the configured spacing.
    """

    def __init__(self, config: PlanarConfig, particles: dict[str, npt.ArrayLike] | None = None) -> None:
        if not isinstance(config, PlanarConfig):
            raise ConfigError(
                f"config = {config!r}: allowed is a PlanarConfig (use PlanarConfig.from_mapping for plain data)"
            )
        self.config = config
        spacing = config.spacing
        if particles is None and not config.blocks:
            raise ConfigError("particles = None: allowed is a particle set when the configuration has no blocks")
        init = checked_particles(
            lattice(config.blocks, spacing, config.gamma) if particles is None else particles, config.h_factor * spacing
        )
        n = init["x"].size
        walls = config.walls
        self._wall_names = tuple(w.name for w in walls)
        self._moving = tuple(w.motion == "moving" for w in walls)
        self._base = np.array([w.point for w in walls], dtype=float).reshape(len(walls), 2)
        low = [config.periodic.get(a, (0.0, 0.0))[0] for a in AXES]
        period = [config.periodic[a][1] - config.periodic[a][0] if a in config.periodic else 0.0 for a in AXES]
        chunks = CHUNKS_PER_THREAD * config.threads if config.threads > 1 else 1
        ws = PlanarWorkspace(
            n,
            64,
            [(*w.point, *w.normal, 0.0) for w in walls],
            perpendicular_pairs(walls),
            low,
            period,
            chunks,
            segment_arrays(walls),
        )
        self._finite_walls = any(w.span is not None for w in walls)
        kernel = KERNELS[config.kernel]
        ws.kernel_id, ws.support = kernel.KERNEL_ID, kernel.SUPPORT
        ws.pair_h_id = PAIR_SMOOTHING[config.pair_h]
        for target, source in (
            ("x", "x"),
            ("y", "y"),
            ("vx", "u"),
            ("vy", "v"),
            ("e", "e"),
            ("m", "m"),
            ("rho", "rho"),
            ("h", "h"),
        ):
            getattr(ws, target)[:n] = init[source]
        ws.h0, ws.rho0 = ws.h[:n].copy(), ws.rho[:n].copy()
        self._ws = ws
        self._kernels = SerialKernels() if config.threads == 1 else ThreadedKernels(config.threads, ws.pairs)
        self._kernels.use_threads()
        self._integrator = INTEGRATORS[config.integrator]({})
        self._own_share = ENERGY_EQUATIONS[config.energy_equation]({}).OWN_SHARE
        self.face_lengths = face_lengths(config, init)
        self._load = PLANAR_WALL_PRESSURES[config.wall_pressure]({}, self.face_lengths)
        sound = np.sqrt(config.gamma * (config.gamma - 1.0) * init["e"])
        setup = PlanarSetup(spacing, float(sound.max()), len(walls), tuple(w.span is not None for w in walls))
        effects = [(name, PLANAR_EFFECTS[name](params, setup)) for name, params in config.effects.items()]
        for _, effect in effects:
            if isinstance(effect, PlanarWallRepulsion):
                ws.repelled |= effect.active
        self._phase = {
            phase: [(name, eff) for name, eff in effects if eff.PHASE == phase]
            for phase in ("smoothing", "ghosts", "rates")
        }
        fused = [(name, eff) for name, eff in self._phase["rates"] if eff.FUSED]
        self._pressure_pass = pressure_pass_terms(dict(fused))
        self._conducts = "heat_conduction" in dict(fused)
        self._fused_names = ("pressure",) + tuple(name for name, _ in fused)
        self._separate_rates = [item for item in self._phase["rates"] if item not in fused]
        self.t = 0.0
        self.steps = 0
        self._evaluations: dict[str, int] = {}
        self._seconds: dict[str, float] = {}
        n_walls = len(walls)
        self._wall_work = np.zeros(n_walls)
        self._wall_impulse = np.zeros((n_walls, 2))
        self._wall_load_work = np.zeros(n_walls)
        self._start = np.empty((5, n))
        self._first_step = math.nan  # the reference of the collapse test
        self._smallest_step = math.inf
        self._rates_current = False
        self._particle_set()
        self._particle_set_current = True
        self._load.calibrate(ws)

    # ------------------------------------------------------------------ evaluation
    def _timed(self, names: tuple[str, ...], fn: Callable[..., Result], *args: Any) -> Result:
        start = time.perf_counter()
        result = fn(*args)
        key = "+".join(names)
        self._seconds[key] = self._seconds.get(key, 0.0) + time.perf_counter() - start
        for name in names:
            self._evaluations[name] = self._evaluations.get(name, 0) + 1
        return result

    def _particle_set(self, smoothing: bool = True) -> None:
        """h (24), ghosts, pairs, density and pressure of the current positions."""
        ws = self._ws
        if smoothing:
            for name, eff in self._phase["smoothing"]:
                self._timed((name,), eff.apply, ws)
        ws.n_total = ws.n_real
        for name, eff in self._phase["ghosts"]:
            self._timed((name,), eff.apply, ws)
        count = self._timed(
            ("neighbour_search",),
            ws.pairs.build,
            ws.x,
            ws.y,
            ws.h,
            ws.n_total,
            ws.n_real,
            ws.ghost_src,
            ws.kernel_id,
            ws.support,
            ws.pair_h_id,
            ws.low,
            ws.period,
        )
        if count == PERIOD_TOO_SHORT:
            raise SimulationError(
                f"at t = {self.t!r} s a smoothing length of up to "
                f"{ws.h[: ws.n_real].max():.4g} m reaches across a periodic "
                f"period ({self.config.periodic}): the gas has expanded too "
                "far for the period; use a longer period"
            )
        p = ws.pairs
        if self._finite_walls:  # line of sight across the segments
            p.count = self._timed(
                ("finite_walls",),
                drop_pairs_out_of_sight,
                ws.x,
                ws.y,
                ws.n_real,
                p.i,
                p.j,
                p.dx,
                p.dy,
                p.w,
                p.f,
                p.count,
                ws.ghost_wall,
                ws.ghost_wall2,
                ws.walls,
                ws.segments,
                ws.period,
            )
        self._timed(
            ("density",),
            self._kernels.summation_density,
            ws.rho,
            ws.m,
            ws.h,
            ws.ghost_src,
            ws.n_real,
            ws.n_total,
            ws.kernel_id,
            ws.pair_h_id,
            p.i,
            p.j,
            p.w,
            p.count,
        )
        equation_of_state(
            ws.rho, ws.e, self.config.gamma, ws.ghost_src, ws.n_real, ws.n_total, ws.p, ws.c, ws.signal, ws.p_over_rho2
        )

    def _rates(self) -> None:
        ws, p = self._ws, self._ws.pairs
        ws.repulsion_force[:] = 0.0
        self._timed(
            self._fused_names,
            self._kernels.pair_rates,
            ws.ax,
            ws.ay,
            ws.dedt,
            ws.signal,
            ws.m,
            ws.vx,
            ws.vy,
            ws.rho,
            ws.c,
            ws.h,
            ws.e,
            ws.p,
            ws.p_over_rho2,
            self._own_share,
            ws.n_real,
            p.i,
            p.j,
            p.dx,
            p.dy,
            p.f,
            p.count,
            ws.pair_h_id,
            *self._pressure_pass,
            ws.conduction_rate,
            ws.ghost_wall,
            ws.ghost_wall2,
            ws.walls,
            ws.wall_force,
            ws.wall_power,
        )
        for name, eff in self._separate_rates:
            self._timed((name,), eff.apply, ws)

    def _evaluate_stage(self, t: float) -> None:
        """Particle set and rates; an arithmetic fault in a kernel becomes a SimulationError."""
        try:
            self._particle_set()
            self._rates()
        except ARITHMETIC_FAULTS as exc:
            raise arithmetic_fault(exc, self._ws, t, self._failure) from exc

    def _failure(self, what: str, t: float, particle: int, by_energy: bool = False) -> str:
        return failure_message(self._ws, t, particle, what, self._wall_names, by_energy)

    def _set_walls(self, t: float, paths: Mapping[int, WallPath]) -> None:
        ws = self._ws
        for w, path in paths.items():
            q, v = path.at(t)
            ws.walls[w, 0:2] = self._base[w] + q * ws.walls[w, 2:4]
            ws.walls[w, 4] = v

    # ------------------------------------------------------------------ time stepping
    def _checked_paths(self, t_end: float, walls: Mapping[str, WallPath] | None) -> dict[int, WallPath]:
        walls = {} if walls is None else walls
        if not isinstance(walls, Mapping):
            raise ConfigError(f"walls = {walls!r}: allowed is a mapping of moving wall names to WallPath")
        moving = {name for name, flag in zip(self._wall_names, self._moving) if flag}
        for name in walls:
            if name not in moving:
                raise ConfigError(f"walls key {name!r}: allowed are the moving walls {sorted(moving)}")
        slack = 1e-12 * max(1.0, abs(t_end))
        paths = {}
        for name in sorted(moving):
            path = walls.get(name)
            if not isinstance(path, WallPath) or path.t0 > self.t + slack or path.t1 < t_end - slack:
                raise ConfigError(
                    f"walls[{name!r}] = {path!r}: the wall is 'moving'; allowed is "
                    f"a WallPath covering [{self.t!r}, {t_end!r}]"
                )
            paths[self._wall_names.index(name)] = path
        return paths

    def advance(self, t_end: float, walls: Mapping[str, WallPath] | None = None) -> int:
        """Integrate from the current time to exactly ``t_end`` in CFL sub-steps.

        ``walls`` maps every moving wall's name to its :class:`fluid.WallPath` over
        [t, t_end]: the displacement along the wall's normal (positive into the gas) from its
        configured position, and its velocity.  Returns the number of sub-steps taken.
        """
        if isinstance(t_end, bool) or not isinstance(t_end, (int, float)) or not math.isfinite(t_end) or t_end < self.t:
            raise ConfigError(f"t_end = {t_end!r}: allowed is a finite number >= the current time {self.t!r}")
        paths = self._checked_paths(t_end, walls)
        self._kernels.use_threads()
        closing = {w: paths[w].velocity_range()[1] if w in paths else 0.0 for w in range(len(self._wall_names))}
        ws, config, n = self._ws, self.config, self._ws.n_real
        stages = self._integrator.stages
        taken = 0
        while self.t < t_end:
            if taken >= config.max_substeps:
                raise SimulationError(
                    f"max_substeps = {config.max_substeps} reached at t = {self.t!r} before t_end = {t_end!r}"
                )
            t0, dt, last = self.t, 0.0, False
            for k, (alpha, beta, c, b) in enumerate(stages):
                self._set_walls(t0 + c * dt, paths)
                self._evaluate_stage(t0 + c * dt)
                if k == 0:
                    dt, last = self._step(t0, t_end, closing)
                self._accumulate_load_work(b * dt, paths)
                bad = rk_stage(
                    alpha,
                    beta * dt,
                    n,
                    self._start,
                    ws.x,
                    ws.y,
                    ws.vx,
                    ws.vy,
                    ws.e,
                    ws.ax,
                    ws.ay,
                    ws.dedt,
                    k == 0,
                    b * dt,
                    ws.wall_force,
                    ws.wall_power,
                    self._wall_impulse,
                    self._wall_work,
                    k == len(stages) - 1,
                )
            if bad >= 0:
                raise SimulationError(
                    self._failure(
                        f"step {self.steps + 1} (dt = {dt:.4g} s) left a state that is not physical", t0 + dt, bad
                    )
                )
            wrap_positions(ws.x, ws.y, n, ws.low, ws.period)
            self.t = t_end if last else t0 + dt
            self.steps += 1
            taken += 1
        self._set_walls(self.t, paths)
        self._particle_set()
        self._rates_current = False
        self._particle_set_current = True
        return taken

    def _step(self, t0: float, t_end: float, closing: Mapping[int, float]) -> tuple[float, bool]:
        """The step from the first stage's rates, its limits and the landing on ``t_end``."""
        ws, config = self._ws, self.config
        # the planar solver limits its step by (26) and the energy criterion, not by the force one
        dt, limiting, which = time_step(
            ws.h, ws.signal, ws.signal, False, ws.e, ws.dedt, ws.n_real, config.courant, 1.0, config.energy_step_factor
        )
        limit = "energy-step criterion" if which == ENERGY_LIMIT else "CFL condition (26)"
        if self._conducts:
            i = int(np.argmax(ws.conduction_rate[: ws.n_real]))
            if ws.conduction_rate[i] * dt > 1.0:
                dt, limiting, limit = 1.0 / ws.conduction_rate[i], i, "heat conduction's stability"
        if self._finite_walls:
            i, w = solid_intruder(ws.x, ws.y, ws.n_real, ws.walls, ws.segments)
            if i >= 0:
                raise SimulationError(
                    self._failure(
                        f"impermeability lost: a particle is inside the solid behind wall {self._wall_names[w]!r}",
                        t0,
                        i,
                    )
                )
        for w, speed in closing.items():
            if self.config.walls[w].span is not None:
                continue
            i, gap, normal_speed = nearest_to_wall(ws.x, ws.y, ws.vx, ws.vy, ws.n_real, ws.walls, w)
            if gap <= 0.0:
                raise SimulationError(
                    self._failure(
                        f"impermeability lost: a particle is at or beyond wall {self._wall_names[w]!r}", t0, i
                    )
                )
            approach = speed - normal_speed
            if approach > 0.0 and config.courant * gap < dt * approach:
                dt, limiting, limit = config.courant * gap / approach, i, "wall's approach"
        if math.isnan(self._first_step):
            self._first_step = dt
        check_step(
            dt,
            config.min_step_fraction * self._first_step,
            self._first_step,
            config.min_step_fraction,
            t0,
            limiting,
            limit,
            self._failure,
        )
        self._smallest_step = min(self._smallest_step, dt)
        remaining = t_end - t0
        if dt >= remaining:
            return remaining, True
        return (0.5 * remaining if 2.0 * dt > remaining else dt), False

    def _accumulate_load_work(self, weight_dt: float, paths: Mapping[int, WallPath]) -> None:
        """Add a stage's load times the wall's velocity into the gas (the interface's view of
        the wall's work on the gas)."""
        for w in paths:
            if self._ws.walls[w, 4] != 0.0:
                self._wall_load_work[w] += weight_dt * self._ws.walls[w, 4] * self._load.load(self._ws, w)

    # ------------------------------------------------------------------ outputs
    def _wall_index(self, name: str) -> int:
        if name not in self._wall_names:
            raise ConfigError(f"wall {name!r}: allowed are {list(self._wall_names)}")
        return self._wall_names.index(name)

    def wall_load(self, name: str) -> float:
        """Normal force per unit depth [N/m] with which the gas pushes wall ``name`` (positive:
        out of the gas), by the configured estimate (:mod:`fluid.planar.wall_load`)."""
        w = self._wall_index(name)
        if not self._particle_set_current:
            self._particle_set(smoothing=False)
            self._particle_set_current = True
        if self._load.NEEDS_RATES and not self._rates_current:
            self._rates()
            self._rates_current = True
        return self._load.load(self._ws, w)

    def face_length(self, name: str) -> float:
        """Length [m] of wall ``name``'s face in contact with the gas (:func:`face_lengths`)."""
        return float(self.face_lengths[self._wall_index(name)])

    def wall_pressure(self, name: str) -> float:
        """Mean pressure on wall ``name`` [Pa]: :meth:`wall_load` over its face length."""
        return self.wall_load(name) / self.face_length(name)

    def wall_position(self, name: str) -> tuple[float, float]:
        """Current ``(displacement along the normal, velocity along the normal)`` of a wall."""
        w = self._wall_index(name)
        ws = self._ws
        q = float(np.dot(ws.walls[w, 0:2] - self._base[w], ws.walls[w, 2:4]))
        return q, float(ws.walls[w, 4])

    def fields(self) -> dict[str, FloatArray]:
        """Copies of the real particles' x, y, u, v, rho, p, e, h, m."""
        ws, n = self._ws, self._ws.n_real
        return {
            key: getattr(ws, name)[:n].copy()
            for key, name in (
                ("x", "x"),
                ("y", "y"),
                ("u", "vx"),
                ("v", "vy"),
                ("rho", "rho"),
                ("p", "p"),
                ("e", "e"),
                ("h", "h"),
                ("m", "m"),
            )
        }

    def diagnostics(self) -> dict[str, Any]:
        """Conserved sums, extrema, steps, wall exchanges and per-component evaluations.

        ``total_energy`` is kinetic + internal + the walls' repulsion potentials (27), when
        configured.  Per wall ``<name>``: ``wall_work_<name>`` and ``wall_impulse_x/y_<name>``
        [J/m, N s/m] are what the wall gave the gas (ghost pairs; the repulsion's force times
        the wall's velocity), so that the change of ``total_energy`` is the sum of the walls'
        works up to time integration error; ``wall_load_work_<name>`` is the integral of the
        wall's load times its velocity into the gas (the interface's view of the same work).
        ``particles_outside`` counts real particles at or beyond a wall (inside a finite wall's
        solid), ``max_penetration`` [m] the deepest.  Per unit depth.
        """
        ws, n = self._ws, self._ws.n_real
        m, vx, vy, e = ws.m[:n], ws.vx[:n], ws.vy[:n], ws.e[:n]
        kinetic = float(0.5 * np.sum(m * (vx * vx + vy * vy)))
        internal = float(np.sum(m * e))
        depth = [-inside_solids(ws.x[:n], ws.y[:n], ws.walls, ws.segments, w) for w in range(len(ws.walls))]
        outside = int(sum(np.sum(d <= 0.0) for d in depth))
        penetration = max([0.0] + [float(-d.min()) for d in depth])
        energies: dict[str, float] = {}
        for phase in self._phase.values():
            for _, effect in phase:
                energies.update(effect.energy(ws))
        out: dict[str, Any] = {
            "t": self.t,
            "mass": float(m.sum()),
            "momentum_x": float(np.dot(m, vx)),
            "momentum_y": float(np.dot(m, vy)),
            "kinetic": kinetic,
            "internal": internal,
            "total_energy": kinetic + internal + sum(energies.get(key, 0.0) for key in REPULSION_ENERGIES),
            "min_rho": float(ws.rho[:n].min()),
            "min_p": float(ws.p[:n].min()),
            "min_e": float(e.min()),
            "steps": self.steps,
            "first_step": self._first_step,
            "smallest_step": self._smallest_step,
            "particles_outside": outside,
            "max_penetration": penetration,
            "n_particles": n,
            "n_ghosts": ws.n_total - n,
            "n_pairs": ws.pairs.count,
            "searches": ws.pairs.searches,
            "evaluations": dict(self._evaluations),
            "seconds": dict(self._seconds),
        }
        out.update(energies)
        for w, name in enumerate(self._wall_names):
            out[f"wall_work_{name}"] = float(self._wall_work[w])
            out[f"wall_impulse_x_{name}"] = float(self._wall_impulse[w, 0])
            out[f"wall_impulse_y_{name}"] = float(self._wall_impulse[w, 1])
            out[f"wall_load_work_{name}"] = float(self._wall_load_work[w])
        return out

    # ------------------------------------------------------------------ state
    def save_state(self) -> dict[str, Any]:
        """Deep copy of everything that affects later results (and of the counters)."""
        ws, n = self._ws, self._ws.n_real
        return {
            "arrays": {k: getattr(ws, k)[:n].copy() for k in _STATE_ARRAYS},
            "pairs": ws.pairs.state(),
            "t": self.t,
            "steps": self.steps,
            "first_step": self._first_step,
            "smallest_step": self._smallest_step,
            "walls": ws.walls.copy(),
            "wall_work": self._wall_work.copy(),
            "wall_impulse": self._wall_impulse.copy(),
            "wall_load_work": self._wall_load_work.copy(),
            "evaluations": dict(self._evaluations),
            "seconds": dict(self._seconds),
        }

    def restore_state(self, state: Mapping[str, Any]) -> None:
        """Return to a state from :meth:`save_state`; the next advance repeats bit for bit."""
        ws, n = self._ws, self._ws.n_real
        for k, values in state["arrays"].items():
            if values.shape != (n,):
                raise ConfigError(
                    f"state['arrays'][{k!r}] has shape {values.shape}: allowed is ({n},), a state of this solver"
                )
            getattr(ws, k)[:n] = values
        ws.pairs.set_state(state["pairs"])
        self.t, self.steps = state["t"], state["steps"]
        self._first_step, self._smallest_step = state["first_step"], state["smallest_step"]
        ws.walls[:] = state["walls"]
        self._wall_work[:] = state["wall_work"]
        self._wall_impulse[:] = state["wall_impulse"]
        self._wall_load_work[:] = state["wall_load_work"]
        self._evaluations = dict(state["evaluations"])
        self._seconds = dict(state["seconds"])
        self._rates_current = False
        self._particle_set_current = False
