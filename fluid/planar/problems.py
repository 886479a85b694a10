"""The planar verification problems as configurations (and particle sets where no gas block
describes the initial state): Sod's tube in a periodic channel, a closed box, Noh's implosion
and Sedov's blast, the last two on the lattices of PySPH's own examples."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..arrays import FloatArray
from ..config import FluidConfig, GasRegion
from ..params import ConfigError
from .config import GasBlock, PlanarConfig, PlanarWall
from .initial import hexagonal_positions, lattice

SOD_LEFT = {"rho": 1.0, "p": 1.0}
SOD_RIGHT = {"rho": 0.125, "p": 0.1}
#: initial particle arrangements of the blast problems
ARRANGEMENTS = ("square", "hexagonal")
#: where the blast's centre lies on the lattice
BLAST_CENTRES = ("particle", "between")
SOD_TIME = 0.15
NOH_TIME = 0.6
SEDOV_TIME = 0.1
#: e of the cold gas of Noh's and Sedov's problems (PySPH's examples: 2.5e-11 and 1e-9)
COLD = 1e-9
#: the scheme for Noh's implosion (measured at 100 x 100, docs/measurements/planar.md): artificial
#: heat conduction against the wall heating at the origin, which with the defaults leaves the
#: centre at 8.9 instead of 16 and puts the shock 9 % ahead (alpha = 3: 11.6 and 3.3 %; alpha = 5:
#: 12.6 and 2.6 % for 6 % more steps, its stability limit seldom the smallest); SSP-RK3 at
#: Courant 1, as the 1D solver's default: 121 steps instead of SSP-RK2's 373 at Courant 0.3, whose
#: shock runs 4.4 % ahead
NOH_SCHEME = {
    "integrator": "ssp_rk3",
    "courant": 1.0,
    "effects": {"artificial_viscosity": {}, "variable_smoothing_length": {}, "heat_conduction": {"alpha": 5.0}},
}
#: the scheme for Sedov's blast (measured at 104 x 104): into a cold square lattice the defaults
#: shoot rows of particles ahead of the shock along the lattice axes and diagonals (112
#: particles beyond 1.07 r_s at t = 0.1, L1(rho) 0.315, growing with resolution); the harmonic
#: pair h, the paper's energy equation (22) and b = 2 keep 64 there and give L1(rho) 0.232
SEDOV_SCHEME = {
    "pair_h": "harmonic",
    "energy_equation": "eq22",
    "effects": {"artificial_viscosity": {"b": 2.0}, "variable_smoothing_length": {}},
}


def end_walls(x_left: float, x_right: float, moving_left: bool = False) -> tuple[PlanarWall, ...]:
    """Walls x = x_left (normal +x) and x = x_right (normal -x), named 'left' and 'right'."""
    return (
        PlanarWall("left", (x_left, 0.0), (1.0, 0.0), "moving" if moving_left else "fixed"),
        PlanarWall("right", (x_right, 0.0), (-1.0, 0.0)),
    )


def sod_channel(cells: int, height_cells: int = 20, **overrides: Any) -> PlanarConfig:
    """Sod's tube (Toro's test 1) on [-0.5, 0.5] x [0, H], membrane at x = 0, walls at the ends,
    periodic across (in y); spacing 1/cells, H = height_cells spacings."""
    dx = 1.0 / cells
    height = height_cells * dx
    blocks = (GasBlock(-0.5, 0.0, 0.0, height, **SOD_LEFT), GasBlock(0.0, 0.5, 0.0, height, **SOD_RIGHT))
    return PlanarConfig(
        blocks=blocks, spacing=dx, walls=end_walls(-0.5, 0.5), periodic={"y": (0.0, height)}, **overrides
    )


def sod_line(cells: int) -> FluidConfig:
    """The same tube for the 1D solver at the same spacing (equal spacing)."""
    return FluidConfig(
        regions=(
            GasRegion(-0.5, 0.0, SOD_LEFT["rho"], 0.0, SOD_LEFT["p"]),
            GasRegion(0.0, 0.5, SOD_RIGHT["rho"], 0.0, SOD_RIGHT["p"]),
        ),
        n_particles=cells,
        spacing="equal_spacing",
    )


def closed_box(cells: int, rho: float = 1.0, p: float = 1.0, **overrides: Any) -> PlanarConfig:
    """A unit square of gas at rest closed by four walls."""
    walls = end_walls(0.0, 1.0) + (
        PlanarWall("bottom", (0.0, 0.0), (0.0, 1.0)),
        PlanarWall("top", (0.0, 1.0), (0.0, -1.0)),
    )
    return PlanarConfig(blocks=(GasBlock(0.0, 1.0, 0.0, 1.0, rho, p),), spacing=1.0 / cells, walls=walls, **overrides)


def noh(cells: int = 100, **overrides: Any) -> tuple[PlanarConfig, dict[str, FloatArray]]:
    """Noh's implosion as in ``pysph.examples.gas_dynamics.noh``: a cells x cells lattice at
    the cell centres of [-1, 1]^2, rho = 1, speed 1 towards the origin, gamma = 5/3, free
    outer boundary, with :data:`NOH_SCHEME` unless ``overrides`` say otherwise.  Returns
    ``(config, particles)``."""
    overrides = {**NOH_SCHEME, "gamma": 5.0 / 3.0, "min_step_fraction": 0.0, **overrides}
    config = PlanarConfig(blocks=(GasBlock(-1.0, 1.0, -1.0, 1.0, 1.0, 1.0),), spacing=2.0 / cells, **overrides)
    particles = lattice(config.blocks, config.spacing, config.gamma)
    r = np.hypot(particles["x"], particles["y"])
    particles["u"], particles["v"] = -particles["x"] / r, -particles["y"] / r
    particles["e"][:] = COLD
    return config, particles


def sedov(
    cells: int = 104,
    energy: float = 1.0,
    arrangement: str = "square",
    centre: str = "particle",
    blast_h: float | None = None,
    **overrides: Any,
) -> tuple[PlanarConfig, dict[str, FloatArray]]:
    """Sedov's blast as in ``pysph.examples.gas_dynamics.sedov``: a cells x cells lattice of
    spacing dx = 1.04/cells with a particle at the origin (x, y in (k - cells/2 + 1) dx),
    rho = 1, gamma = 5/3, free outer boundary; ``energy`` deposited in the particles within
    2 ``blast_h`` of the origin with the profile of the cubic spline of h = ``blast_h``
    (default 2.4 dx: the example's initial conditions), the rest cold; with
    :data:`SEDOV_SCHEME` unless ``overrides`` say otherwise.  Returns ``(config, particles)``.

    ``arrangement`` (:data:`ARRANGEMENTS`): ``"square"``, the example's lattice, or
    ``"hexagonal"``, the close-packed lattice with the same particles per unit area over the
    same square (:func:`fluid.planar.initial.hexagonal_positions`), each particle's mass
    rho dx^2, its share of the area.  ``centre`` (:data:`BLAST_CENTRES`): ``"particle"``, a
    particle at the origin (the example's), or ``"between"``, the origin between particles (at
    the corner of four square cells, or the centre of a triangle of the hexagonal lattice), so
    that no row of the lattice along its nearest neighbours runs through the blast's centre:
    the particles of such rows are shot ahead of the shock (docs/measurements/planar.md).  A
    fixed ``blast_h`` gives every resolution the same initial state: the default shrinks the
    deposit with the spacing, and the shock's lead over the exact one grows with it.
    """
    if arrangement not in ARRANGEMENTS:
        raise ConfigError(f"arrangement = {arrangement!r}: allowed are {list(ARRANGEMENTS)}")
    if centre not in BLAST_CENTRES:
        raise ConfigError(f"centre = {centre!r}: allowed are {list(BLAST_CENTRES)}")
    dx = 1.04 / cells
    width = 2.4 * dx if blast_h is None else blast_h
    if isinstance(width, bool) or not isinstance(width, (int, float)) or not width >= 0.5 * dx:
        raise ConfigError(f"blast_h = {blast_h!r}: allowed is a number >= half the spacing ({0.5 * dx!r} m) or None")
    overrides = {**SEDOV_SCHEME, "gamma": 5.0 / 3.0, "min_step_fraction": 0.0, **overrides}
    low = -(cells // 2 - 1) * dx - 0.5 * dx
    config = PlanarConfig(
        blocks=(GasBlock(low, low + cells * dx, low, low + cells * dx, 1.0, 1.0),), spacing=dx, **overrides
    )
    particles = lattice(config.blocks, dx, config.gamma)
    if arrangement == "hexagonal":
        a = dx * np.sqrt(2.0 / np.sqrt(3.0))
        origin = (0.0, 0.0) if centre == "particle" else (-0.5 * a, -a / (2.0 * np.sqrt(3.0)))
        x, y = hexagonal_positions(low, low + cells * dx, low, low + cells * dx, dx, origin)
        particles = {k: np.full(x.size, values[0]) for k, values in particles.items()}
        particles["x"], particles["y"] = x, y
    elif centre == "between":
        particles["x"] += 0.5 * dx
        particles["y"] += 0.5 * dx
    q = np.hypot(particles["x"], particles["y"]) / width
    spline = np.where(q < 1.0, 1.0 - 1.5 * q * q + 0.75 * q**3, np.where(q < 2.0, 0.25 * (2.0 - q) ** 3, 0.0))
    particles["e"] = COLD + energy * spline / np.sum(particles["m"] * spline)
    return config, particles
