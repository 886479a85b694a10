"""Configuration of the planar solver as data: :class:`GasBlock`, :class:`PlanarWall`,
:class:`PlanarConfig` and their mappings (validated: errors name the key, the value and what is
allowed)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from ..arrays import FloatT
from ..config import PAIR_SMOOTHING, _number
from ..energy import ENERGY_EQUATIONS
from ..integrators import INTEGRATORS
from ..kernels import KERNELS
from ..params import ConfigError, lookup, resolve_params
from .effects import PLANAR_EFFECTS
from .wall_load import PLANAR_WALL_PRESSURES

WALL_MOTIONS = ("fixed", "moving")
AXES = ("x", "y")
#: how far (in lattice spacings) a block may stick out of a wall's half-plane (round-off)
_INSIDE_SLACK = 1e-9

DEFAULT_EFFECTS: dict[str, dict[str, Any]] = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {},
}
#: the numeric parameters besides the spacing: what is allowed (those of fluid.FluidConfig)
_NUMBERS = {
    "gamma": ("a number > 1", lambda v: v > 1),
    "courant": ("a number in (0, 1]", lambda v: 0 < v <= 1),
    "h_factor": ("a number in (0.5, 10]", lambda v: 0.5 < v <= 10),
    "energy_step_factor": ("a number in (0, 1]", lambda v: 0 < v <= 1),
    "min_step_fraction": ("a number in [0, 1) (0: never stop on a small step)", lambda v: 0 <= v < 1),
}


def rectangles_overlap(a: Sequence[tuple[float, float]], b: Sequence[tuple[float, float]], slack: float) -> bool:
    """Whether two rectangles (their four corners each, any orientation) overlap by more than
    ``slack`` (separating axes: the sides' directions of both)."""
    axes = []
    for corners in (a, b):
        for (x0, y0), (x1, y1) in ((corners[0], corners[1]), (corners[0], corners[2])):
            length = math.hypot(x1 - x0, y1 - y0)
            axes.append(((x1 - x0) / length, (y1 - y0) / length))
    for ax, ay in axes:
        pa = [x * ax + y * ay for x, y in a]
        pb = [x * ax + y * ay for x, y in b]
        if min(max(pa), max(pb)) - max(min(pa), min(pb)) <= slack:
            return False
    return True


def _finite(name: str, value: Any) -> float:
    return _number(name, value, "a finite number", lambda v: True)


def _keys(what: str, data: Any, required: tuple[str, ...], optional: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(data, Mapping):
        raise ConfigError(f"{what} = {data!r}: allowed is a mapping with keys {list(required + optional)}")
    unknown = sorted(set(data) - set(required) - set(optional))
    if unknown:
        raise ConfigError(f"{what} key {unknown[0]!r}: allowed are {list(required + optional)}")
    missing = [k for k in required if k not in data]
    if missing:
        raise ConfigError(f"{what} {dict(data)!r}: missing {missing[0]!r}")
    return data


@dataclass(frozen=True)
class GasBlock:
    """A rectangle [x_start, x_end] x [y_start, y_end] of uniform gas: density, pressure and
    velocity (u, v)."""

    x_start: float
    x_end: float
    y_start: float
    y_end: float
    rho: float
    p: float
    u: float = 0.0
    v: float = 0.0

    FIELDS = ("x_start", "x_end", "y_start", "y_end", "rho", "p", "u", "v")

    def __post_init__(self) -> None:
        for name in ("x_start", "x_end", "y_start", "y_end", "u", "v"):
            object.__setattr__(self, name, _finite(f"GasBlock.{name}", getattr(self, name)))
        for name in ("rho", "p"):
            object.__setattr__(
                self, name, _number(f"GasBlock.{name}", getattr(self, name), "a number > 0", lambda v: v > 0)
            )
        for low, high in (("x_start", "x_end"), ("y_start", "y_end")):
            if getattr(self, high) <= getattr(self, low):
                raise ConfigError(
                    f"GasBlock.{high} = {getattr(self, high)!r}: allowed is a number > {low} = {getattr(self, low)!r}"
                )

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "GasBlock":
        data = _keys("blocks entry", data, cls.FIELDS[:6], ("u", "v"))
        return cls(**dict(data))

    def to_mapping(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in self.FIELDS}

    def corners(self) -> tuple[tuple[float, float], ...]:
        return (
            (self.x_start, self.y_start),
            (self.x_end, self.y_start),
            (self.x_start, self.y_end),
            (self.x_end, self.y_end),
        )


@dataclass(frozen=True)
class PlanarWall:
    """A straight wall: the line through ``point`` with the unit ``normal`` pointing into the
    gas.  A ``"moving"`` wall moves along its normal, by the displacement (positive into the
    gas) a :class:`fluid.WallPath` gives to ``PlanarSolver.advance``.

    With ``span = (s0, s1)`` the wall is finite (fixed only): the segment of the line at the
    tangent coordinates s0 <= s <= s1 from ``point`` along t = (-normal_y, normal_x), the face of
    the solid rectangle ``depth`` deep behind it (:mod:`fluid.planar.segments`;
    :func:`fluid.planar.obstacle_walls` makes the four faces of a rectangular obstacle).
    Without a span the wall is the whole line and the solid the half-plane behind it.
    """

    name: str
    point: tuple[float, float]
    normal: tuple[float, float]
    motion: str = "fixed"
    span: tuple[float, float] | None = None
    depth: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"walls entry name = {self.name!r}: allowed is a non-empty string")
        where = f"walls[{self.name!r}]"
        for key in ("point", "normal"):
            value = getattr(self, key)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
                raise ConfigError(f"{where}.{key} = {value!r}: allowed is a pair of numbers")
            object.__setattr__(self, key, tuple(_finite(f"{where}.{key}", c) for c in value))
        length = math.hypot(*self.normal)
        if length == 0.0:
            raise ConfigError(f"{where}.normal = {self.normal!r}: allowed is a non-zero vector")
        object.__setattr__(self, "normal", (self.normal[0] / length, self.normal[1] / length))
        if self.motion not in WALL_MOTIONS:
            raise ConfigError(f"{where}.motion = {self.motion!r}: allowed are {list(WALL_MOTIONS)}")
        if self.span is None:
            if self.depth is not None:
                raise ConfigError(f"{where}.depth = {self.depth!r}: allowed only with a span (a finite wall)")
            return
        span = self.span
        if isinstance(span, (str, bytes)) or not hasattr(span, "__len__") or len(span) != 2:
            raise ConfigError(f"{where}.span = {span!r}: allowed is a pair of numbers [s0, s1] with s0 < s1")
        s0, s1 = (_finite(f"{where}.span", c) for c in span)
        if s1 <= s0:
            raise ConfigError(f"{where}.span = {list(span)!r}: allowed is [s0, s1] with s0 < s1")
        object.__setattr__(self, "span", (s0, s1))
        object.__setattr__(
            self,
            "depth",
            _number(
                f"{where}.depth", self.depth, "a finite number > 0 (the solid behind the segment)", lambda v: v > 0
            ),
        )
        if self.motion != "fixed":
            raise ConfigError(f"{where}.motion = {self.motion!r} with a span: allowed is 'fixed' (a finite wall)")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "PlanarWall":
        data = _keys("walls entry", data, ("name", "point", "normal"), ("motion", "span", "depth"))
        return cls(**dict(data))

    def to_mapping(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name,
            "point": list(self.point),
            "normal": list(self.normal),
            "motion": self.motion,
        }
        if self.span is not None:
            out.update(span=list(self.span), depth=self.depth)
        return out

    def distance(self, x: FloatT, y: FloatT) -> FloatT:
        """Signed distance of (x, y) from the wall's line, positive on the gas side."""
        return (x - self.point[0]) * self.normal[0] + (y - self.point[1]) * self.normal[1]

    def solid_corners(self) -> tuple[tuple[float, float], ...]:
        """The corners of a finite wall's solid: the segment's ends and those ``depth`` behind."""
        if self.span is None or self.depth is None:
            raise ValueError(f"wall {self.name!r} is a whole line: its solid is a half-plane")
        (px, py), (nx, ny) = self.point, self.normal
        tx, ty = -ny, nx
        return tuple((px + s * tx - r * nx, py + s * ty - r * ny) for s in self.span for r in (0.0, self.depth))


@dataclass(frozen=True)
class PlanarConfig:
    """Complete, validated configuration of :class:`fluid.planar.PlanarSolver`.

    Parameters
    ----------
    blocks : sequence of GasBlock
        Non-overlapping rectangles of gas, each filled with a square lattice of spacing
        ``spacing`` (particles at the cell centres, mass rho spacing^2: equal spacing, so a
        density jump is a mass jump); their sides must be multiples of ``spacing``.  Empty when
        the solver is given its initial particles.
    spacing : float
        Lattice spacing [m] (> 0): the initial smoothing length is ``h_factor`` times it.
    walls : sequence of PlanarWall
        Straight walls (half-planes): every block lies on their gas side.  Perpendicular walls
        meeting at a corner get corner ghosts (mirrored across both).
    periodic : mapping
        ``{"x": [low, high]}`` and/or ``{"y": [...]}``: the gas is periodic in that direction
        with that period; the blocks lie within it and fill a whole number of spacings.
    gamma, kernel, courant, integrator, h_factor, pair_h, energy_equation,
    energy_step_factor, max_substeps : as in :class:`fluid.FluidConfig`
    effects : mapping
        ``{effect name: {parameter: value}}`` from :data:`fluid.planar.PLANAR_EFFECTS`; an
        effect not listed is off and never evaluated.
    wall_pressure : str
        Name in :data:`fluid.planar.PLANAR_WALL_PRESSURES`: how the load on a wall is estimated.
    min_step_fraction : float
        Stop with a :class:`fluid.SimulationError` when a step falls below this fraction of the
        first step (0: never).  The reference is the first step taken, not the initial sound
        speed: a cold gas (Noh's implosion) has no sound speed to take a step from.
    threads : int
        numba threads of the pair list's filter, the pair loops and the particle updates
        (:mod:`fluid.planar.threads`; 1, the default: serial).  The results equal the serial
        ones to round-off.
    """

    blocks: Sequence[GasBlock]
    spacing: float
    walls: Sequence[PlanarWall] = ()
    periodic: Mapping[str, Sequence[float]] = field(default_factory=dict)
    gamma: float = 1.4
    kernel: str = "gaussian"
    effects: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: dict(DEFAULT_EFFECTS))
    courant: float = 0.3
    integrator: str = "ssp_rk2"
    h_factor: float = 1.3
    pair_h: str = "arithmetic"
    energy_equation: str = "compatible"
    wall_pressure: str = "ghost_pressure"
    energy_step_factor: float = 0.3
    min_step_fraction: float = 1e-4
    max_substeps: int = 10_000_000
    threads: int = 1

    def __post_init__(self) -> None:
        blocks = tuple(self.blocks)
        if not all(isinstance(b, GasBlock) for b in blocks):
            raise ConfigError(
                f"blocks = {self.blocks!r}: allowed is a sequence of GasBlock "
                "(empty when the solver is given its particles)"
            )
        object.__setattr__(self, "blocks", blocks)
        dx = _number("spacing", self.spacing, "a number > 0", lambda v: v > 0)
        object.__setattr__(self, "spacing", dx)
        walls = tuple(self.walls)
        if not all(isinstance(w, PlanarWall) for w in walls):
            raise ConfigError(f"walls = {self.walls!r}: allowed is a sequence of PlanarWall")
        names = [w.name for w in walls]
        if len(set(names)) != len(names):
            raise ConfigError(f"walls names = {names!r}: allowed are distinct names")
        object.__setattr__(self, "walls", walls)
        for name, (allowed, ok) in _NUMBERS.items():
            object.__setattr__(self, name, _number(name, getattr(self, name), allowed, ok))
        for name in ("max_substeps", "threads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"{name} = {value!r}: allowed is an integer >= 1")
        finite = [w.name for w in walls if w.span is not None]
        if self.threads > 1 and finite:
            # the line-of-sight filter removes pairs in place, which would move the bands of
            # pairs that the threaded loops are given
            raise ConfigError(
                f"threads = {self.threads!r} with finite walls {finite!r}: allowed is threads = 1 "
                "(the pair loops of a channel with finite walls run serially)"
            )
        if self.pair_h not in PAIR_SMOOTHING:
            raise ConfigError(f"pair_h = {self.pair_h!r}: allowed are {sorted(PAIR_SMOOTHING)}")
        lookup(KERNELS, "kernel", self.kernel)
        lookup(INTEGRATORS, "integrator", self.integrator)
        lookup(ENERGY_EQUATIONS, "energy_equation", self.energy_equation)
        lookup(PLANAR_WALL_PRESSURES, "wall_pressure", self.wall_pressure)
        object.__setattr__(self, "effects", self._resolved_effects())
        object.__setattr__(self, "periodic", self._resolved_periodic())
        self._check_geometry()

    def _resolved_effects(self) -> dict[str, dict[str, Any]]:
        if not isinstance(self.effects, Mapping):
            raise ConfigError(
                f"effects = {self.effects!r}: allowed is a mapping of effect names "
                f"({sorted(PLANAR_EFFECTS)}) to parameter mappings"
            )
        return {
            name: resolve_params(f"effects.{name}", lookup(PLANAR_EFFECTS, "effects key", name).PARAMS, params)
            for name, params in self.effects.items()
        }

    def _resolved_periodic(self) -> dict[str, tuple[float, float]]:
        if not isinstance(self.periodic, Mapping):
            raise ConfigError(f"periodic = {self.periodic!r}: allowed is a mapping of 'x' and/or 'y' to [low, high]")
        resolved = {}
        for axis, bounds in self.periodic.items():
            if axis not in AXES:
                raise ConfigError(f"periodic key {axis!r}: allowed are {list(AXES)}")
            if isinstance(bounds, (str, bytes)) or not hasattr(bounds, "__len__") or len(bounds) != 2:
                raise ConfigError(f"periodic.{axis} = {bounds!r}: allowed is [low, high]")
            low, high = (_finite(f"periodic.{axis}", b) for b in bounds)
            if high <= low:
                raise ConfigError(f"periodic.{axis} = {list(bounds)!r}: allowed is low < high")
            resolved[axis] = (low, high)
        return resolved

    def _check_geometry(self) -> None:
        dx = self.spacing
        for k, block in enumerate(self.blocks):
            for axis, low, high in (("x", block.x_start, block.x_end), ("y", block.y_start, block.y_end)):
                cells = (high - low) / dx
                if abs(cells - round(cells)) > 1e-6 or round(cells) < 1:
                    raise ConfigError(
                        f"blocks[{k}] extent in {axis} = {high - low!r}: allowed is a whole number of spacings ({dx!r})"
                    )
                if axis in self.periodic:
                    p_low, p_high = self.periodic[axis]
                    if low < p_low - _INSIDE_SLACK * dx or high > p_high + _INSIDE_SLACK * dx:
                        raise ConfigError(
                            f"blocks[{k}] {axis} range [{low!r}, {high!r}]: "
                            f"allowed is within periodic.{axis} = "
                            f"[{p_low!r}, {p_high!r}]"
                        )
            for wall in self.walls:
                if wall.span is None:
                    inside = any(wall.distance(*c) < -_INSIDE_SLACK * dx for c in block.corners())
                else:
                    inside = rectangles_overlap(block.corners(), wall.solid_corners(), _INSIDE_SLACK * dx)
                if inside:
                    raise ConfigError(
                        f"blocks[{k}] = {block.to_mapping()!r}: allowed is a block "
                        f"on the gas side of wall {wall.name!r}"
                        + ("" if wall.span is None else " (outside the solid behind its segment)")
                    )
            for m in range(k):
                other = self.blocks[m]
                if (
                    min(block.x_end, other.x_end) - max(block.x_start, other.x_start) > 1e-9 * dx
                    and min(block.y_end, other.y_end) - max(block.y_start, other.y_start) > 1e-9 * dx
                ):
                    raise ConfigError(f"blocks[{k}] overlaps blocks[{m}]: allowed are non-overlapping blocks")
        for segment in (w for w in self.walls if w.span is not None):
            for wall in (w for w in self.walls if w.span is None):
                if any(wall.distance(*c) < -_INSIDE_SLACK * dx for c in segment.solid_corners()):
                    raise ConfigError(
                        f"walls[{segment.name!r}]: its solid reaches behind wall {wall.name!r}: allowed "
                        "is a finite wall whose solid lies on the gas side of every whole wall"
                    )
        for axis, (low, high) in self.periodic.items():
            cells = (high - low) / dx
            if abs(cells - round(cells)) > 1e-6:
                raise ConfigError(
                    f"periodic.{axis} period {high - low!r}: allowed is a whole number of spacings ({dx!r})"
                )
            support = KERNELS[self.kernel].SUPPORT * self.h_factor * dx
            if high - low <= 2.0 * support:
                raise ConfigError(
                    f"periodic.{axis} period {high - low!r}: allowed is more than "
                    f"twice the kernel support {support:.4g} m"
                )

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "PlanarConfig":
        """Build and validate from plain data (JSON/YAML)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"planar fluid configuration = {data!r}: allowed is a mapping")
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"planar fluid configuration key {unknown[0]!r}: allowed are {sorted(known)}")
        for key in ("blocks", "spacing"):
            if key not in data:
                raise ConfigError(f"planar fluid configuration: missing {key!r}")
        kwargs = dict(data)
        for key, cls_ in (("blocks", GasBlock), ("walls", PlanarWall)):
            entries = kwargs.get(key, ())
            if isinstance(entries, (str, bytes, Mapping)) or not hasattr(entries, "__iter__"):
                raise ConfigError(f"{key} = {entries!r}: allowed is a list of mappings")
            kwargs[key] = tuple(cls_.from_mapping(e) for e in entries)
        return cls(**kwargs)

    def to_mapping(self) -> dict[str, Any]:
        """Plain-data form; ``PlanarConfig.from_mapping(cfg.to_mapping()) == cfg``."""
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["blocks"] = [b.to_mapping() for b in self.blocks]
        out["walls"] = [w.to_mapping() for w in self.walls]
        out["periodic"] = {axis: list(bounds) for axis, bounds in self.periodic.items()}
        out["effects"] = {name: dict(params) for name, params in self.effects.items()}
        return out
