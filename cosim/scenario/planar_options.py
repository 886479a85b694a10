"""``fluid.dimension: 2``: the tube as a straight channel in the plane (:mod:`fluid.planar`).

The scene keeps the 1D keys: the tube along x, its regions, ``n_particles`` (the particles along
the tube: the lattice spacing is the tube length over it), the gas, the effects and the solver
options. The channel is ``channel_rows`` spacings high and periodic across, so a gas state that
is uniform across stays so: the 1D scene's flow, computed in the plane. The piston is the wall at
``x_left`` (its displacement along +x, into the gas, as the 1D fluid FMU's left wall) and the
planar fluid FMU gives the pressure integrated over its face; the force connection's area A is
then the face (the channel height times a depth) as in 1D.

Only the declarations of :mod:`fluid.planar` are read here; the run's FMU validates its
``config`` again with ``PlanarConfig.from_mapping``.
"""

from __future__ import annotations

from typing import Any

from fluid import ConfigError
from fluid.planar import PLANAR_EFFECTS, PlanarConfig, obstacle_walls

from ..spec import REQUIRED, ListOf, Problems, Scalar, Section, Toggle
from . import fluid_options

#: the fluid FMU each dimension runs
FLUID_FMUS = {1: "fsi_fluid", 2: "fsi_planar_fluid"}
#: solver options of a 1D scene the planar solver shares (the others are 1D only)
SHARED_OPTIONS = ("kernel", "integrator", "pair_h", "courant", "h_factor", "max_substeps", "threads")
#: 1D options whose values the planar solver cannot honour: key -> the value it computes with
FIXED_OPTIONS = {"density": "summation", "spacing": "equal_spacing"}

DIMENSION = Scalar(
    int,
    1,
    "1: the tube as a line (fluid.SPHSolver, FMU fsi_fluid); 2: the tube as a straight "
    "channel in the plane, periodic across (fluid.planar.PlanarSolver, FMU "
    "fsi_planar_fluid): n_particles particles along the tube in each of channel_rows rows "
    "at the equal spacing (x_right - x_left) / n_particles, the piston at x_left, its "
    "load the pressure integrated over its face",
    choices=tuple(FLUID_FMUS),
)
#: rows across the channel when neither channel_rows nor channel_height is given
DEFAULT_ROWS = 24
CHANNEL_ROWS = Scalar(
    int,
    None,
    "dimension 2: rows of particles across the channel (its height: channel_rows "
    f"spacings, periodic; default {DEFAULT_ROWS}, or channel_height / spacing); the period must hold "
    "twice the kernel support of the most expanded gas (2 x 3 h with the Gaussian)",
    low=1,
    nullable=True,
)
CHANNEL_HEIGHT = Scalar(
    float,
    None,
    "dimension 2: the channel's height (its period across) whatever the resolution, instead "
    "of channel_rows: a whole number of spacings (x_right - x_left) / n_particles",
    low=0.0,
    low_open=True,
    unit="m",
    nullable=True,
)
OBSTACLE = Section(
    {
        "x_start": Scalar(float, REQUIRED, "left side", unit="m"),
        "x_end": Scalar(float, REQUIRED, "right side", unit="m"),
        "y_start": Scalar(float, REQUIRED, "lower side (the channel spans y in [0, its height])", unit="m"),
        "y_end": Scalar(float, REQUIRED, "upper side", unit="m"),
    },
    doc="a fixed solid rectangle in the channel, its sides on the lattice (whole spacings)",
)
OBSTACLE_REPULSION = Toggle(
    Section(
        {p.name: fluid_options.scalar(p) for p in PLANAR_EFFECTS["obstacle_repulsion"].PARAMS},
        doc="the parameters of (27), as fluid.effects.wall_repulsion's",
    ),
    doc="dimension 2: the repulsive force (27) of the obstacles' faces only (the planar effect "
    "obstacle_repulsion): it keeps the gas flowing along a face or round a corner out of the "
    "block, where the mirrors' push vanishes; off when left out",
)
OBSTACLES = ListOf(
    OBSTACLE,
    [],
    "dimension 2: fixed rectangular obstacles in the channel (fluid.planar.obstacle_walls: "
    "finite walls, mirror ghosts seen through their faces; fluid.obstacle_repulsion keeps the "
    "gas flowing along them out); the gas fills the channel around them",
)


def channel_rows(fluid: dict[str, Any]) -> int:
    """The rows across a 2D scene's channel (``channel_rows``, from ``channel_height``, or the
    default)."""
    if fluid.get("channel_height") is not None:
        return int(round(fluid["channel_height"] / spacing_of(fluid)))
    return DEFAULT_ROWS if fluid.get("channel_rows") is None else fluid["channel_rows"]


def spacing_of(fluid: dict[str, Any]) -> float:
    return (fluid["tube"]["x_right"] - fluid["tube"]["x_left"]) / fluid["n_particles"]


def _around(
    x_start: float, x_end: float, height: float, obstacles: list[dict[str, Any]]
) -> list[tuple[float, float, float, float]]:
    """Rectangles (x0, x1, y0, y1) tiling [x_start, x_end] x [0, height] outside the obstacles."""
    edges = sorted({x_start, x_end} | {e for o in obstacles for e in (o["x_start"], o["x_end"]) if x_start < e < x_end})
    tiles = []
    for x0, x1 in zip(edges, edges[1:]):
        covered = sorted((o["y_start"], o["y_end"]) for o in obstacles if o["x_start"] < x1 and o["x_end"] > x0)
        y = 0.0
        for y0, y1 in covered + [(height, height)]:
            if y0 > y:
                tiles.append((x0, x1, y, y0))
            y = max(y, y1)
    return tiles


def planar_config_mapping(fluid: dict[str, Any]) -> dict[str, Any]:
    """The mapping ``PlanarConfig.from_mapping`` reads for a resolved 2D ``fluid`` section."""
    x_left, x_right = fluid["tube"]["x_left"], fluid["tube"]["x_right"]
    spacing = spacing_of(fluid)
    height = channel_rows(fluid) * spacing
    line = fluid_options.fluid_config_mapping(fluid)  # region edges made exact
    obstacles = fluid.get("obstacles", [])
    blocks = [
        {"x_start": x0, "x_end": x1, "y_start": y0, "y_end": y1, "rho": r["rho"], "p": r["p"], "u": r["u"]}
        for r in line["regions"]
        for x0, x1, y0, y1 in _around(r["x_start"], r["x_end"], height, obstacles)
    ]
    walls = [
        {
            "name": "left",
            "point": [x_left, 0.0],
            "normal": [1.0, 0.0],
            "motion": "moving" if fluid["left"] == "piston" else "fixed",
        },
        {"name": "right", "point": [x_right, 0.0], "normal": [-1.0, 0.0], "motion": "fixed"},
    ]
    for k, o in enumerate(obstacles):
        faces = obstacle_walls(f"obstacle{k}", o["x_start"], o["x_end"], o["y_start"], o["y_end"])
        walls += [face.to_mapping() for face in faces]
    effects = {name: dict(params) for name, params in fluid["effects"].items()}
    if fluid.get("obstacle_repulsion") is not None:
        effects["obstacle_repulsion"] = dict(fluid["obstacle_repulsion"])
    if "body_force" in effects:  # the tube's g is along x
        effects["body_force"] = {"gx": effects["body_force"].get("g", 0.0), "gy": 0.0}
    config = {
        "blocks": blocks,
        "spacing": spacing,
        "walls": walls,
        "periodic": {"y": [0.0, height]},
        "gamma": fluid["gamma"],
        "effects": effects,
    }
    config.update({key: fluid[key] for key in SHARED_OPTIONS})
    return config


def check_line(fluid: dict[str, Any], path: str, problems: Problems) -> None:
    """What a 1D scene may not state: the 2D channel's keys."""
    for key in ("channel_rows", "channel_height", "obstacle_repulsion"):
        if fluid.get(key) is not None:
            problems.add(f"{path}.{key}", f"{fluid[key]!r} with dimension 1; allowed only with dimension 2")
    if fluid.get("obstacles"):
        problems.add(f"{path}.obstacles", "obstacles with dimension 1; allowed only with dimension 2 (a channel)")


def check_channel(fluid: dict[str, Any], path: str, problems: Problems) -> None:
    """The channel's height and its obstacles: on the lattice, inside the channel, apart."""
    spacing = spacing_of(fluid)
    if fluid.get("channel_height") is not None:
        if fluid.get("channel_rows") is not None:
            problems.add(f"{path}.channel_height", "given with channel_rows; allowed: one of the two")
        rows = fluid["channel_height"] / spacing
        if abs(rows - round(rows)) > 1e-6 or round(rows) < 1:
            problems.add(
                f"{path}.channel_height",
                f"{fluid['channel_height']!r} is {rows:.6g} spacings of {spacing:.6g} m; allowed: a whole number",
            )
            return
    height = channel_rows(fluid) * spacing
    x_left, x_right = fluid["tube"]["x_left"], fluid["tube"]["x_right"]
    obstacles = fluid.get("obstacles", [])
    for k, o in enumerate(obstacles):
        where = f"{path}.obstacles[{k}]"
        for key, low, high in (("x", x_left, x_right), ("y", 0.0, height)):
            start, end = o[f"{key}_start"], o[f"{key}_end"]
            if not low < start < end < high:
                problems.add(
                    f"{where}.{key}_start",
                    f"[{start!r}, {end!r}]; allowed: {low!r} < {key}_start < {key}_end < {high!r} (inside the channel)",
                )
            for name, value in ((f"{key}_start", start), (f"{key}_end", end)):
                cells = value / spacing
                if abs(cells - round(cells)) > 1e-6:
                    problems.add(f"{where}.{name}", f"{value!r}; allowed: a multiple of the spacing {spacing:.6g} m")
        for m in range(k):
            other = obstacles[m]
            if all(o[f"{a}_start"] < other[f"{a}_end"] and other[f"{a}_start"] < o[f"{a}_end"] for a in "xy"):
                problems.add(where, f"overlaps obstacles[{m}]; allowed: obstacles apart")
    if obstacles and fluid["threads"] > 1:
        # an obstacle's faces are finite walls: the line-of-sight filter removes pairs in place,
        # which would move the bands of pairs the threaded loops are given (fluid.planar.PlanarConfig)
        problems.add(
            f"{path}.threads",
            f"{fluid['threads']!r} with {len(obstacles)} obstacle(s) in {path}.obstacles; allowed: threads 1 "
            "with obstacles (their finite walls run the pair loops serially), or threads > 1 without obstacles",
        )


def check_planar(fluid: dict[str, Any], path: str, problems: Problems) -> None:
    """What a 2D scene may not state: a piston other than at x_left, a 1D-only effect or option."""
    if fluid["left"] != "piston" or fluid["right"] != "fixed":
        problems.add(
            f"{path}.left",
            f"left = {fluid['left']!r}, right = {fluid['right']!r} with dimension 2; allowed: "
            "left 'piston', right 'fixed' (the planar fluid FMU drives one wall, the "
            "piston at x_left, along +x)",
        )
    for name in fluid["effects"]:
        if name not in PLANAR_EFFECTS:
            problems.add(
                f"{path}.effects.{name}",
                f"not available with dimension 2; allowed: {', '.join(PLANAR_EFFECTS)} (fluid.planar.PLANAR_EFFECTS)",
            )
    for key, value in FIXED_OPTIONS.items():
        if fluid[key] != value:
            problems.add(
                f"{path}.{key}",
                f"{fluid[key]!r} with dimension 2; allowed: {value!r} (the planar gas is a "
                "square lattice of summation density)",
            )


def check_planar_config(mapping: dict[str, Any]) -> str | None:
    """``PlanarConfig.from_mapping``'s own verdict (None when valid)."""
    try:
        PlanarConfig.from_mapping(mapping)
    except ConfigError as exc:
        return str(exc)
    return None
