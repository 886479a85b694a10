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
from fluid.planar import PLANAR_EFFECTS, PlanarConfig

from ..spec import Problems, Scalar
from . import fluid_options

#: the fluid FMU each dimension runs
FLUID_FMUS = {1: "fsi_fluid", 2: "fsi_planar_fluid"}
#: solver options of a 1D scene the planar solver shares (the others are 1D only)
SHARED_OPTIONS = ("kernel", "integrator", "pair_h", "courant", "h_factor", "max_substeps")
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
CHANNEL_ROWS = Scalar(
    int,
    24,
    "dimension 2: rows of particles across the channel (its height: channel_rows "
    "spacings, periodic); the period must hold twice the kernel support of the most "
    "expanded gas (2 x 3 h with the Gaussian)",
    low=1,
)


def planar_config_mapping(fluid: dict[str, Any]) -> dict[str, Any]:
    """The mapping ``PlanarConfig.from_mapping`` reads for a resolved 2D ``fluid`` section."""
    x_left, x_right = fluid["tube"]["x_left"], fluid["tube"]["x_right"]
    spacing = (x_right - x_left) / fluid["n_particles"]
    height = fluid["channel_rows"] * spacing
    line = fluid_options.fluid_config_mapping(fluid)  # region edges made exact
    blocks = [
        {
            "x_start": r["x_start"],
            "x_end": r["x_end"],
            "y_start": 0.0,
            "y_end": height,
            "rho": r["rho"],
            "p": r["p"],
            "u": r["u"],
        }
        for r in line["regions"]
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
    effects = {name: dict(params) for name, params in fluid["effects"].items()}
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
