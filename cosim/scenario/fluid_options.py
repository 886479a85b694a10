"""The fluid options a scenario may set, derived from the fluid package's declarations.

The fluid package owns the truth about its options and its effects: each is declared once as a
``fluid.Param`` (type, default, allowed values, meaning): the solver's options in
``fluid.config.OPTIONS``, each effect's parameters in its ``PARAMS``. This module turns them into
scenario-schema nodes, so a new effect or a changed bound in ``fluid/`` reaches the scenario
schema, ``cosim schema`` and ``cosim plan`` without an edit here. Only the *declarations* are read;
the run itself talks to the fluid FMU, which validates its ``config`` again with
``FluidConfig.from_mapping``.
"""

from __future__ import annotations

from typing import Any

import fluid
from fluid import config as fluid_config

from ..spec import REQUIRED, Scalar, Section, Toggle

#: the solver options a scenario sets, in the order the reference lists them (the others keep
#: their ``fluid.FluidConfig`` defaults inside the fluid FMU)
SCENARIO_OPTIONS = (
    "kernel",
    "density",
    "integrator",
    "spacing",
    "pair_h",
    "courant",
    "h_factor",
    "max_substeps",
    "threads",
)
_PARAMS = {param.name: param for param in fluid_config.OPTIONS}


def _first_line(cls: type) -> str:
    return (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else ""


def scalar(param: fluid.Param, default: object = None) -> Scalar:
    """A ``fluid.Param`` as a schema :class:`Scalar`: the same kind, default, range, choices and doc."""
    return Scalar(
        param.kind,
        param.default if default is None else default,
        param.doc,
        low=param.low,
        high=param.high,
        low_open=param.low_open,
        high_open=param.high_open,
        choices=param.choices,
    )


#: ``n_particles`` has no default in a scenario: a run names its resolution
N_PARTICLES = scalar(_PARAMS["n_particles"], default=REQUIRED)
GAMMA = scalar(_PARAMS["gamma"])
#: solver options besides the gas's: key -> Scalar
OPTIONS = {name: scalar(_PARAMS[name]) for name in SCENARIO_OPTIONS}

DEFAULT_EFFECTS = {name: dict(params) for name, params in fluid_config.DEFAULT_EFFECTS.items()}


def effects_section() -> Section:
    """Schema of ``fluid.effects``: one :class:`Toggle` per effect of ``fluid.EFFECTS``."""
    return Section(
        {
            name: Toggle(Section({p.name: scalar(p) for p in cls.PARAMS}, doc=_first_line(cls)), doc=_first_line(cls))
            for name, cls in fluid.EFFECTS.items()
        },
        default=DEFAULT_EFFECTS,
        doc="effects to compute (fluid.EFFECTS); one left out is not computed",
    )


def fluid_config_mapping(fluid_section: dict[str, Any]) -> dict[str, Any]:
    """Translate the resolved ``fluid`` section to the mapping ``FluidConfig.from_mapping`` reads.

    The schema accepts region edges that meet within its tolerance (1e-12 of the tube length:
    ``0.1 + 0.2`` meets ``0.3``); ``FluidConfig`` needs them exact, so each region starts where the
    previous one ends, the first at ``tube.x_left``, and the last ends at ``tube.x_right``.
    """
    regions = [
        dict(x_start=r["x_start"], x_end=r["x_end"], rho=r["rho"], u=r["u"], p=r["p"]) for r in fluid_section["regions"]
    ]
    regions[0]["x_start"] = fluid_section["tube"]["x_left"]
    for previous, region in zip(regions, regions[1:]):
        region["x_start"] = previous["x_end"]
    regions[-1]["x_end"] = fluid_section["tube"]["x_right"]
    config = {
        "regions": regions,
        "n_particles": fluid_section["n_particles"],
        "gamma": fluid_section["gamma"],
        "left_wall": "moving" if fluid_section["left"] == "piston" else "fixed",
        "right_wall": "moving" if fluid_section["right"] == "piston" else "fixed",
        "effects": {name: dict(params) for name, params in fluid_section["effects"].items()},
    }
    for key in OPTIONS:
        config[key] = fluid_section[key]
    return config


def check_fluid_config(mapping: dict[str, Any]) -> str | None:
    """``FluidConfig.from_mapping``'s own verdict (None when valid): catches rules only it knows."""
    try:
        fluid.FluidConfig.from_mapping(mapping)
    except fluid.ConfigError as exc:
        return str(exc)
    return None


#: the keys of the fluid FMU's configuration a scenario's fluid section states
CONFIG_KEYS = ("regions", "n_particles", "gamma", "left_wall", "right_wall", "effects") + tuple(OPTIONS)


def fluid_section_of_config(config: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The ``fluid`` section whose :func:`fluid_config_mapping` is ``config`` (a fluid FMU's
    configuration read back: an SSP package's parameter value), and what keeps it from being one.

    The tube spans the regions; a moving wall is the piston's end; the effects default to the
    fluid package's set, as ``FluidConfig.from_mapping`` takes them; an option a scenario does not
    set (``fluid.config.OPTIONS`` beyond :data:`SCENARIO_OPTIONS`) cannot be stated by one.
    """
    problems = [
        f"key {key!r}: a scenario's fluid section cannot state it; allowed keys: {', '.join(CONFIG_KEYS)}"
        for key in config
        if key not in CONFIG_KEYS
    ]
    regions = config.get("regions")
    if not isinstance(regions, list) or not regions or not all(isinstance(r, dict) for r in regions):
        return {}, problems + [
            f"regions = {regions!r}: allowed is a list of gas regions {{x_start, x_end, rho, u, p}} from left to right"
        ]
    walls = {end: config.get(f"{end}_wall", "fixed") for end in ("left", "right")}
    for end, wall in walls.items():
        if wall not in ("moving", "fixed"):
            problems.append(f"{end}_wall = {wall!r}: allowed: 'moving' (the piston) or 'fixed'")
    section = {
        "tube": {"x_left": regions[0].get("x_start"), "x_right": regions[-1].get("x_end")},
        "left": "piston" if walls["left"] == "moving" else "fixed",
        "right": "piston" if walls["right"] == "moving" else "fixed",
        "regions": [dict(region) for region in regions],
        "effects": {name: dict(params) for name, params in config.get("effects", DEFAULT_EFFECTS).items()},
    }
    section.update({key: config[key] for key in ("n_particles", "gamma") + tuple(OPTIONS) if key in config})
    return section, problems
