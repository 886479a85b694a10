"""Fluid configuration as data: :class:`GasRegion`, :class:`FluidConfig` and their mappings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from .density import DENSITY_MODELS
from .effects import EFFECTS
from .energy import ENERGY_EQUATIONS
from .integrators import INTEGRATORS
from .kernels import KERNELS
from .params import ConfigError, Param, lookup, resolve_params
from .wall_pressure import WALL_PRESSURES

WALL_KINDS = ("fixed", "moving")
SPACINGS = ("equal_mass", "equal_spacing")
PAIR_SMOOTHING = {"arithmetic": 0, "eq25": 1, "harmonic": 2}
#: h_ii / h_i of each pair rule: the smoothing scale a particle interacts over
SELF_PAIR_H = {"arithmetic": 1.0, "eq25": 0.5, "harmonic": 1.0}


def _summaries(registry: Mapping[str, type]) -> str:
    return "; ".join(f"{name}: {(cls.__doc__ or '').strip().splitlines()[0]}" for name, cls in registry.items())


#: the solver's options besides the regions, the walls and the effects, each declared once: type,
#: default, allowed values and meaning (:class:`FluidConfig` validates them; a scenario schema
#: derives its keys from them)
OPTIONS = (
    Param("n_particles", int, 500, "number of SPH particles, shared among the regions (at least one each)", low=2),
    Param("gamma", float, 1.4, "ratio of specific heats of the ideal gas", low=1.0, low_open=True),
    Param("kernel", str, "gaussian", "smoothing kernel: " + _summaries(KERNELS), choices=tuple(KERNELS)),
    Param("density", str, "summation", "density form: " + _summaries(DENSITY_MODELS), choices=tuple(DENSITY_MODELS)),
    Param("spacing", str, "equal_mass", "initial particle placement", choices=SPACINGS),
    Param("courant", float, 1.0, "Courant factor of the CFL step, eq. (26)", low=0.0, high=1.0, low_open=True),
    Param("integrator", str, "ssp_rk3", "time integrator of the SPH equations", choices=tuple(INTEGRATORS)),
    Param("h_factor", float, 1.3, "initial h / initial particle spacing", low=0.5, high=10.0, low_open=True),
    Param("pair_h", str, "arithmetic", "pair smoothing length, eqs. (19)/(25)", choices=tuple(PAIR_SMOOTHING)),
    Param(
        "wall_pressure", str, "ghost_pressure", "how the pressure on a wall is estimated", choices=tuple(WALL_PRESSURES)
    ),
    Param("energy_equation", str, "compatible", "form of the energy equation", choices=tuple(ENERGY_EQUATIONS)),
    Param(
        "conservative_energy_step",
        bool,
        True,
        "give each step's pair work to the internal energy with the step's mean velocity",
    ),
    Param(
        "force_step_factor",
        float,
        0.3,
        "C_f of the force criterion dt <= C_f sqrt(h / |a|) and of the wall-approach limit",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Param(
        "energy_step_factor",
        float,
        0.3,
        "C_e of the energy-step criterion dt <= C_e e / |de/dt|",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Param(
        "min_step_fraction",
        float,
        1e-4,
        "stop when a step falls below this fraction of the initial CFL step (0: never)",
        low=0.0,
        high=1.0,
        high_open=True,
    ),
    Param("max_substeps", int, 10_000_000, "safety limit of CFL sub-steps per advance", low=1),
    Param("threads", int, 1, "threads of the kernels that have a parallel form (1: serial)", low=1),
)
_DEFAULT = {p.name: p.default for p in OPTIONS}

# Measured on Sod (README, "Sod"): variable h is needed in the rarefaction, where a constant h
# loses its neighbours as the gas expands and the profile breaks.
DEFAULT_EFFECTS: dict[str, dict[str, Any]] = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {},
}


def _number(name: str, value: Any, allowed: str, ok: Callable[[float], bool]) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or not ok(value):
        raise ConfigError(f"{name} = {value!r}: allowed is {allowed}")
    return float(value)


@dataclass(frozen=True)
class GasRegion:
    """A piecewise-constant gas state on [x_start, x_end]: density, velocity, pressure."""

    x_start: float
    x_end: float
    rho: float
    u: float
    p: float

    def __post_init__(self) -> None:
        for name in ("x_start", "x_end", "u"):
            object.__setattr__(
                self, name, _number(f"GasRegion.{name}", getattr(self, name), "a finite number", lambda v: True)
            )
        for name in ("rho", "p"):
            object.__setattr__(
                self, name, _number(f"GasRegion.{name}", getattr(self, name), "a number > 0", lambda v: v > 0)
            )
        if self.x_end <= self.x_start:
            raise ConfigError(f"GasRegion.x_end = {self.x_end!r}: allowed is a number > x_start = {self.x_start!r}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "GasRegion":
        """Build from ``{"x_start", "x_end", "rho", "u", "p"}`` (``u`` defaults to 0)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"regions entry = {data!r}: allowed is a mapping with keys x_start, x_end, rho, u, p")
        unknown = sorted(set(data) - {"x_start", "x_end", "rho", "u", "p"})
        if unknown:
            raise ConfigError(f"regions entry key {unknown[0]!r}: allowed are x_start, x_end, rho, u, p")
        missing = [k for k in ("x_start", "x_end", "rho", "p") if k not in data]
        if missing:
            raise ConfigError(f"regions entry {dict(data)!r}: missing {missing[0]!r}")
        return cls(data["x_start"], data["x_end"], data["rho"], data.get("u", 0.0), data["p"])

    def to_mapping(self) -> dict:
        return {"x_start": self.x_start, "x_end": self.x_end, "rho": self.rho, "u": self.u, "p": self.p}


@dataclass(frozen=True)
class FluidConfig:
    """Complete, validated configuration of :class:`fluid.SPHSolver`.

    Parameters
    ----------
    regions : sequence of GasRegion
        Contiguous gas regions, left to right; the tube ends (walls) are the first
        ``x_start`` and the last ``x_end``.
    n_particles : int
        Number of real particles (>= 2), shared among the regions.
    gamma : float
        Ratio of specific heats (> 1) of the ideal gas.
    left_wall, right_wall : {"fixed", "moving"}
        A moving wall follows the :class:`fluid.WallPath` given to ``advance``.
    kernel : str
        Name in :data:`fluid.kernels.KERNELS`.  The default is the Gaussian, not the paper's
        quartic (12): on a uniform lattice the quartic's discrete sum over-estimates the density
        by an error that does not shrink with N, which stalls Sod's convergence; the Gaussian's
        is far smaller (docs/measurements/fluid.md, "Kernel").
    density : str
        Name in :data:`fluid.density.DENSITY_MODELS`.
    spacing : {"equal_mass", "equal_spacing"}
        Equal-mass particles (the paper; each region gets a whole number of particles, so masses
        differ between regions by the rounding) or equal spacing.
    effects : mapping
        ``{effect name: {parameter: value}}`` from :data:`fluid.effects.EFFECTS`; an effect not
        listed is off and never evaluated.
    courant : float
        Courant factor in (0, 1] of the CFL condition (26), dt = courant min_i h_ii / s_i over
        each particle's own smoothing scale h_ii (h_i; h_i / 2 with ``pair_h="eq25"``).
    integrator : str
        Name in :data:`fluid.integrators.INTEGRATORS`.  The default, SSP-RK3 at ``courant``
        1.0, is at least as accurate as SSP-RK2 at 0.3 in about a third of its steps: SSP-RK2's
        step is limited by its own time error, not by stability (docs/measurements/fluid.md,
        "Time step").
    h_factor : float
        Initial smoothing length over the initial particle spacing, h0 = h_factor * dx.
    pair_h : {"arithmetic", "eq25", "harmonic"}
        Pair smoothing length: the arithmetic mean of (19) (default: it is what the paper uses in
        the artificial viscosity, and it reduces to h for equal h), (25) exactly as printed,
        h_i h_j/(h_i + h_j) (half the harmonic mean: it halves the support for equal h, so
        h_factor must be doubled to keep the same neighbours), or the harmonic mean
        2 h_i h_j/(h_i + h_j), the properly scaled form of (25).
    wall_pressure : str
        Name in :data:`fluid.wall_pressure.WALL_PRESSURES`: how ``SPHSolver.wall_pressure``
        estimates the pressure on a wall: ``"ghost_pressure"`` (default; the push of the
        pressure term across the wall), ``"wall_force"`` (the whole force the wall exerts on the
        gas), ``"mls_limited"`` or ``"mls"`` (the paper's diffuse approximation, limited or
        not); why the default, see :mod:`fluid.wall_pressure`.
    energy_equation : str
        Name in :data:`fluid.energy.ENERGY_EQUATIONS`: ``"compatible"`` (default) or the paper's
        ``"eq22"``; why the default, see :mod:`fluid.energy`.
    conservative_energy_step : bool
        Give each step's pair work (pressure, artificial and physical viscosity) to the internal
        energy with the step's mean velocity (v^n + v^(n+1))/2, so that the time integration
        conserves the total energy to round-off (:mod:`fluid.conservative_step`).
        ``False``: each stage's rate with its own velocities (the plain Runge–Kutta step).
    force_step_factor : float
        C_f in (0, 1] of the force criterion dt <= C_f sqrt(h_i/|a_i|) of the forces that act on
        single particles (a body force, the wall repulsion (27) and its contact limit) and of
        the wall-approach limit (no wall closes more than C_f of its gap to the nearest particle
        in one step): limits of accuracy at a contact, not of acoustic stability, so they keep
        their own factor whatever ``courant`` (:func:`fluid.step_kernels.time_step`).
    energy_step_factor : float
        C_e in (0, 1] of the energy-step criterion dt <= C_e e_i / |de_i/dt| (particles whose e
        falls), beside the CFL condition (26): no step takes more than that fraction of a
        particle's internal energy (:func:`fluid.step_kernels.time_step`).
    min_step_fraction : float
        The integration stops with a :class:`fluid.SimulationError` naming the particle, its
        state and the likely cause as soon as a step falls below this fraction of the CFL step
        of the initial state: a collapsing time step otherwise runs for hours towards
        ``max_substeps``.  Measured smallest step of the hard cases: 0.024 of the initial one
        (hard compression; docs/measurements/fluid.md, "Robustness"), 240 times the default.
    max_substeps : int
        Safety limit of CFL sub-steps in one ``advance``.
    threads : int
        Threads of the kernels that have a parallel form (:mod:`fluid.parallel_kernels`,
        :mod:`fluid.parallel_pairs`, :mod:`fluid.parallel_conservative`: the pair list,
        summation density, equation of state, pressure and artificial viscosity, Runge–Kutta
        update, time step, conservative energy step, smoothing length); 1 (default) is serial
        and uses the ahead-of-time kernels (:mod:`fluid.compiled`).  The results equal the
        serial ones to round-off.  Threads pay only for large N on cores of their own: each
        stage has ~13 parallel regions that wait for every thread (docs/measurements/fluid.md,
        "Threads": on a 2-core machine with another job on it they were slower at every N).
    """

    regions: tuple
    n_particles: int = _DEFAULT["n_particles"]
    gamma: float = _DEFAULT["gamma"]
    left_wall: str = "fixed"
    right_wall: str = "fixed"
    kernel: str = _DEFAULT["kernel"]
    density: str = _DEFAULT["density"]
    spacing: str = _DEFAULT["spacing"]
    effects: Any = field(default_factory=lambda: dict(DEFAULT_EFFECTS))
    courant: float = _DEFAULT["courant"]
    integrator: str = _DEFAULT["integrator"]
    h_factor: float = _DEFAULT["h_factor"]
    pair_h: str = _DEFAULT["pair_h"]
    wall_pressure: str = _DEFAULT["wall_pressure"]
    energy_equation: str = _DEFAULT["energy_equation"]
    conservative_energy_step: bool = _DEFAULT["conservative_energy_step"]
    force_step_factor: float = _DEFAULT["force_step_factor"]
    energy_step_factor: float = _DEFAULT["energy_step_factor"]
    min_step_fraction: float = _DEFAULT["min_step_fraction"]
    max_substeps: int = _DEFAULT["max_substeps"]
    threads: int = _DEFAULT["threads"]

    def __post_init__(self) -> None:
        regions = tuple(self.regions)
        if not regions or not all(isinstance(r, GasRegion) for r in regions):
            raise ConfigError(f"regions = {self.regions!r}: allowed is a non-empty sequence of GasRegion")
        for k in range(1, len(regions)):
            if regions[k].x_start != regions[k - 1].x_end:
                raise ConfigError(
                    f"regions[{k}].x_start = {regions[k].x_start!r}: allowed is exactly the end "
                    f"of regions[{k - 1}] ({regions[k - 1].x_end!r}); regions must be contiguous "
                    "(no gaps, no overlaps)"
                )
        object.__setattr__(self, "regions", regions)
        for param in OPTIONS:
            object.__setattr__(self, param.name, param.check(getattr(self, param.name), ""))
        if self.n_particles < len(regions):
            raise ConfigError(
                f"n_particles = {self.n_particles!r}: allowed is an integer >= {len(regions)} (one per region)"
            )
        for name in ("left_wall", "right_wall"):
            if getattr(self, name) not in WALL_KINDS:
                raise ConfigError(f"{name} = {getattr(self, name)!r}: allowed are {list(WALL_KINDS)}")
        effects = self.effects
        if not isinstance(effects, Mapping):
            raise ConfigError(
                f"effects = {effects!r}: allowed is a mapping of effect names ({sorted(EFFECTS)}) to parameter mappings"
            )
        resolved = {}
        for name, params in effects.items():
            cls = lookup(EFFECTS, "effects key", name)
            resolved[name] = resolve_params(f"effects.{name}", cls.PARAMS, params)
        object.__setattr__(self, "effects", resolved)

    @property
    def x_left(self) -> float:
        """Initial position of the left wall."""
        return self.regions[0].x_start

    @property
    def x_right(self) -> float:
        """Initial position of the right wall."""
        return self.regions[-1].x_end

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "FluidConfig":
        """Build and validate from plain data (JSON/YAML): regions as a list of mappings."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"fluid configuration = {data!r}: allowed is a mapping")
        known = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"fluid configuration key {unknown[0]!r}: allowed are {sorted(known)}")
        if "regions" not in data:
            raise ConfigError("fluid configuration: missing 'regions'")
        regions = data["regions"]
        if isinstance(regions, (str, bytes)) or not hasattr(regions, "__iter__"):
            raise ConfigError(f"regions = {regions!r}: allowed is a list of mappings")
        kwargs = dict(data)
        kwargs["regions"] = tuple(GasRegion.from_mapping(r) for r in regions)
        return cls(**kwargs)

    def to_mapping(self) -> dict:
        """Plain-data form; ``FluidConfig.from_mapping(cfg.to_mapping()) == cfg``."""
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["regions"] = [r.to_mapping() for r in self.regions]
        out["effects"] = {name: dict(params) for name, params in self.effects.items()}
        return out
