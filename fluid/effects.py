"""Physical terms as switchable components (registry :data:`EFFECTS`).

Each effect declares its parameters as data (``PARAMS``) and a ``PHASE`` saying where in a
right-hand-side evaluation it runs:

- ``"smoothing"`` — before the particle set is formed (it sets h);
- ``"ghosts"`` — adds virtual particles after the real ones, before the neighbour search;
- ``"rates"`` — adds into the rate arrays after density and pressure.

An effect that is not configured is not instantiated, so it is never evaluated.  ``apply(ws)``
receives the solver workspace (arrays and the pair list; see :mod:`fluid.core_kernels`).
:class:`BaseEffect` is the contract over the solver's workspace and initial facts; the 1D
solver's effects derive from :class:`Effect`, the planar solver's from
:class:`fluid.planar.effects.PlanarEffect`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Generic, Mapping, TypeVar

import numpy as np

from .arrays import FloatArray
from .compiled import (
    artificial_conduction,
    artificial_viscosity,
    body_force,
    strain_rate,
    viscous_stress,
    wall_repulsion,
)
from .params import ConfigError, Param

if TYPE_CHECKING:
    from .workspace import InitialSetup, Workspace

WorkspaceT = TypeVar("WorkspaceT")  #: the arrays a solver's effects act on
SetupT = TypeVar("SetupT")  #: the facts of the initial particle set they derive parameters from


class BaseEffect(Generic[WorkspaceT, SetupT]):
    """An effect of a solver whose workspace is ``WorkspaceT``: its parameters as data
    (``PARAMS``), its ``PHASE``, what it adds to a right-hand side and to the energy balance."""

    PARAMS: tuple[Param, ...] = ()
    PHASE = "rates"

    def __init__(self, params: Mapping[str, Any], setup: SetupT) -> None:
        """``params`` checked and completed with defaults; ``setup``: the solver's facts of the
        initial particle set (spacing, largest sound speed)."""
        self.params = params

    def apply(self, ws: WorkspaceT) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def energy(self, ws: WorkspaceT) -> dict[str, float]:
        """Energies this effect adds to the balance (e.g. a potential), ``{name: J/m^2}``."""
        return {}


class Effect(BaseEffect["Workspace", "InitialSetup"]):
    """Base of the 1D effect registry entries: ``setup`` is the solver's
    :class:`fluid.workspace.InitialSetup` (spacing at walls, c0)."""

    #: whether ``apply`` raises ``ws.force_signal`` (the force criterion's signal speed)
    FORCE_LIMITED = False

    def signal_floor(self, h: FloatArray) -> float | FloatArray:
        """The smallest signal speed of the CFL condition (26) this effect imposes on each
        particle (0 when none); the solver's initial step, the reference of the collapse test,
        includes it."""
        return 0.0

    def force_signal_floor(self, h: FloatArray) -> float | FloatArray:
        """The same for the force criterion (``FluidConfig.force_step_factor``): the smallest
        sqrt(h |a|) this effect imposes (0 when none)."""
        return 0.0


class ArtificialViscosity(Effect):
    """Monaghan's artificial viscosity Theta_ij, eqs. (17)–(19), in (21) and (22)."""

    PARAMS = (
        Param("a", float, 1.0, "linear (bulk) coefficient of (17)", low=0.0),
        Param("b", float, 1.0, "quadratic (von Neumann–Richtmyer) coefficient of (17)", low=0.0),
        Param(
            "phi_factor",
            float,
            0.1,
            "varphi = phi_factor * h_ij in (18), keeps phi finite",
            low=0.0,
            low_open=True,
            high=1.0,
        ),
    )

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.a, self.b, self.phi_factor = params["a"], params["b"], params["phi_factor"]

    def apply(self, ws: Workspace) -> None:
        p = ws.pairs
        artificial_viscosity(
            ws.acc,
            ws.dedt,
            ws.signal,
            ws.m,
            ws.v,
            ws.rho,
            ws.c,
            ws.h,
            ws.n_real,
            p.i,
            p.j,
            p.dx,
            p.gw,
            p.count,
            ws.pair_h_id,
            self.a,
            self.b,
            self.phi_factor,
            ws.ghost_side,
            ws.wall_force,
            ws.wall_power,
            p.ea,
            p.eb,
        )


class PhysicalViscosity(Effect):
    """Navier–Stokes viscous stress, eqs. (15)–(16), and its heating in (22)."""

    PARAMS = (Param("mu", float, 1.8e-5, "dynamic viscosity [Pa s]", low=0.0),)

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.mu = params["mu"]

    def apply(self, ws: Workspace) -> None:
        p = ws.pairs
        strain_rate(ws.scratch, ws.m, ws.v, ws.rho, ws.n_real, p.i, p.j, p.gw, p.count, ws.ghost_src, ws.n_total)
        viscous_stress(
            ws.acc,
            ws.dedt,
            ws.signal,
            ws.m,
            ws.v,
            ws.rho,
            ws.h,
            ws.scratch,
            self.mu,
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


class WallRepulsion(Effect):
    """Repulsive force of the type-1 wall particles, eq. (27), with n1 = 12, n2 = 4.

    r0 = ``r0_factor`` times the initial particle spacing at that wall; the default 0.5 is the
    initial gap between the wall and its first particle, so a gas at rest feels no force and the
    force only acts on a particle pushed closer to the wall than the initial lattice puts it.
    The strength ("gamma" of (27), called D here to avoid the ratio of specific heats) is
    ``strength_factor`` times the square of the largest initial sound speed [m^2/s^2].
    """

    PARAMS = (
        Param("strength_factor", float, 1.0, "D / c0_max^2 of (27)", low=0.0, low_open=True),
        Param("r0_factor", float, 0.5, "r0 / initial particle spacing at the wall", low=0.0, low_open=True, high=2.0),
        Param("n1", int, 12, "repulsive exponent n1 of (27)", low=1),
        Param("n2", int, 4, "attractive exponent n2 of (27)", low=0),
    )
    FORCE_LIMITED = True

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.n1, self.n2 = repulsion_exponents(params)
        self.r0 = np.array([params["r0_factor"] * setup.wall_spacing[0], params["r0_factor"] * setup.wall_spacing[1]])
        self.strength = params["strength_factor"] * setup.sound_speed_max**2

    def apply(self, ws: Workspace) -> None:
        wall_repulsion(
            ws.acc,
            ws.force_signal,
            ws.m,
            ws.x,
            ws.v,
            ws.h,
            ws.n_real,
            ws.wall_x,
            ws.wall_v,
            ws.wall_active,
            self.r0,
            self.strength,
            self.n1,
            self.n2,
            ws.wall_force,
            ws.wall_power,
        )


def repulsion_exponents(params: Mapping[str, Any]) -> tuple[float, float]:
    """``(n1, n2)`` of (27) from the wall repulsion's parameters, or a ConfigError unless
    n1 > n2 (the force repels at short range)."""
    if params["n1"] <= params["n2"]:
        raise ConfigError(
            f"effects.wall_repulsion.n1 = {params['n1']!r}: allowed is an integer > n2 = {params['n2']!r}"
        )
    return float(params["n1"]), float(params["n2"])


class MirrorParticles(Effect):
    """Type-2 virtual particles mirrored across each wall (velocity 2 v_wall - v).

    Every real particle closer to a wall than the kernel support of the largest h is mirrored,
    so a real particle near the wall sees a complete support.
    """

    PHASE = "ghosts"

    def apply(self, ws: Workspace) -> None:
        ws.make_ghosts(ws.kernels.make_mirror_ghosts)


class VariableSmoothingLength(Effect):
    """Smoothing length varying with density, eq. (24): h = h0 (rho0/rho)^(1/d), h >= min_ratio h0.

    ``min_ratio`` 0 (the default) is (24) as printed; in the plane a bound keeps the rows of a
    lattice squeezed along one direction coupled (:mod:`fluid.planar.effects`)."""

    PARAMS = (Param("min_ratio", float, 0.0, "lower bound of h / h0 (0: none)", low=0.0, high=1.0),)
    PHASE = "smoothing"

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.min_ratio: float = params["min_ratio"]

    def apply(self, ws: Workspace) -> None:
        ws.kernels.variable_smoothing_length(ws.h, ws.h0, ws.rho0, ws.rho, ws.n_real, 1, self.min_ratio)


class HeatConduction(Effect):
    """Artificial heat conduction (Monaghan 1997; Price 2008) against wall heating, in (22).

    A wall that starts to push, or a shock that forms at it, leaves the first particles with
    too much entropy (e too high, rho too low at the same pressure: "wall heating", Noh 1987).
    Conducting e between approaching particles spreads that excess over the shock's width while
    the shock passes; a uniform gas at rest has no e differences and no approaching pairs, so
    it is untouched.  ``alpha`` weighs the compression signal |v_ij . x_ij|/|x_ij| (approaching
    pairs only), ``alpha_pressure`` Price's pressure signal sqrt(|p_i - p_j|/rhobar).
    """

    PARAMS = (
        Param("alpha", float, 1.0, "weight of the compression signal speed", low=0.0),
        Param("alpha_pressure", float, 0.0, "weight of the pressure signal speed (Price 2008)", low=0.0),
    )

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.alpha, self.alpha_pressure = params["alpha"], params["alpha_pressure"]

    def apply(self, ws: Workspace) -> None:
        p = ws.pairs
        artificial_conduction(
            ws.dedt,
            ws.signal,
            ws.m,
            ws.v,
            ws.e,
            ws.rho,
            ws.p,
            ws.c,
            ws.n_real,
            p.i,
            p.j,
            p.dx,
            p.gw,
            p.count,
            self.alpha,
            self.alpha_pressure,
        )


class BodyForce(Effect):
    """Constant body force per unit mass g along the tube (+x), in the momentum equation (21).

    The default is standard gravity pointing to -x: a vertical tube with x upwards.  The gas
    gains the potential energy -g sum_i m_i x_i, reported as ``potential_energy`` so that the
    total energy kinetic + internal + potential is what a closed tube conserves.
    """

    PARAMS = (Param("g", float, -9.80665, "acceleration along +x [m/s^2]"),)
    FORCE_LIMITED = True

    def __init__(self, params: dict[str, Any], setup: InitialSetup) -> None:
        super().__init__(params, setup)
        self.g = params["g"]

    def apply(self, ws: Workspace) -> None:
        body_force(ws.acc, ws.force_signal, ws.h, ws.n_real, self.g)

    def force_signal_floor(self, h: FloatArray) -> float | FloatArray:
        return np.sqrt(h * abs(self.g))  # the free-fall limit of :func:`body_force`

    def energy(self, ws: Workspace) -> dict[str, float]:
        n = ws.n_real
        return {"potential_energy": float(-self.g * np.dot(ws.m[:n], ws.x[:n]))}


EFFECTS = {
    "artificial_viscosity": ArtificialViscosity,
    "physical_viscosity": PhysicalViscosity,
    "wall_repulsion": WallRepulsion,
    "mirror_particles": MirrorParticles,
    "variable_smoothing_length": VariableSmoothingLength,
    "heat_conduction": HeatConduction,
    "body_force": BodyForce,
}
