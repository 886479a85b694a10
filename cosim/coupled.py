"""The coupled system a strategy drives: two FMU sides, the connections, the interface energy.

Strategies see only these operations (all values in the *structure's* coordinates and units):

- :meth:`CoupledSystem.advance_fluid` ``(t0, h, q_end, v_end) -> p_end`` — move the wall to
  ``(q_end, v_end)`` (through the displacement/velocity connections) and advance the fluid;
- :meth:`CoupledSystem.advance_structure` ``(t0, h, force_end) -> q_end`` — advance the structure;
- :meth:`CoupledSystem.force` ``(p) -> F`` — the force connection, e.g. ``-A (p - p_ambient)``;
- :meth:`save` / :meth:`restore` / :meth:`free` — both FMUs' states and the master's own
  interface bookkeeping (for implicit coupling with rollback).

Attributes ``q, v, a, p, F`` hold the interface at the start of the current step ``t_n`` (``a_prev``
at ``t_{n-1}``), ``q_end, v_end, a_end, p_end, F_end`` the latest values inside the step.

**Interface energy** (Piperno & Farhat 2001). Over every fluid (sub-)step the work the fluid does on
the wall, ``W_F += F((p_0 + p_1)/2) (q^F_1 - q^F_0)`` — the force computed from the fluid's own
pressure, times the wall displacement the *fluid* was given — and over every structure (sub-)step
the work the structure receives, ``W_S += Fbar (q_1 - q_0)`` — the force it was given (its mean
over the step for an FMU that interpolates its input linearly, the held value otherwise), times
its own displacement increment (an FMU given the force ramped over the step, by input derivatives
or intermediate update, sees that mean too). ``E_interface = W_S - W_F`` is the energy the coupling scheme
*created* (negative: destroyed); an exact coupling makes it zero. ``gross_work`` accumulates
``|F_gas (q^F_1 - q^F_0)|`` (the force connection without its offset, the ambient part): all the
energy the gas exchanged with the wall, the divergence guard's scale (:mod:`cosim.guard`). Both
works use only the mapped force and displacement, so they hold for any structure FMU.

**Impulses of the step.** ``impulse_structure`` accumulates ``Fbar h`` over the current coupling
step's structure (sub-)steps: the impulse the structure was given. ``impulse_fluid`` accumulates
``F(p_mean) h`` over its fluid (sub-)steps, ``p_mean`` the fluid's output ``mean_wall_pressure``
(its pressure's mean over the step, from its own sub-steps) when it has one (``fluid_mean``),
else ``F(p_end) h`` (a stand-in: the estimator then does not read it). Both are zero again after
:meth:`commit` and are restored with the bookkeeping.

``dissipated`` accumulates ``c (v_0^2 + v_1^2) / 2 h`` over every structure (sub-)step when the
master integrates the damper's energy of an FMU that reports none (``dissipation = c``,
:mod:`cosim.structure_energy`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .time_grid import TimeGrid

#: the fluid's optional output of its wall pressure's mean over the last step
MEAN_PRESSURE = "mean_wall_pressure"
#: the fluid's optional output of the gas density at its wall
WALL_DENSITY = "wall_density"


class Side:
    """One FMU instance in its role: fast input setter, output getter (interface + diagnostics).

    ``interpolate``: the FMU is given its inputs ramped linearly over each step, from ``starts``
    (the values at the step's start) to ``inputs`` (those at its end), through the FMI mechanism
    its version has (:mod:`cosim.fmi`); otherwise it gets ``inputs`` before the step.
    """

    def __init__(
        self,
        instance: Any,  # a cosim.fmi instance (Instance2 | Instance3): a layer above this module
        inputs: list[str],
        outputs: list[str],
        diagnostics: list[str],
        interpolate: bool = False,
    ) -> None:
        self.instance = instance
        self.input_names, self.output_names, self.diagnostic_names = list(inputs), list(outputs), list(diagnostics)
        self.set_inputs = instance.real_setter(self.input_names)
        self.get_outputs = instance.real_getter(self.output_names + self.diagnostic_names)
        self.inputs = self.set_inputs.values
        self.outputs = self.get_outputs.values
        self.starts = type(self.inputs)() if interpolate else None
        #: set inputs, doStep, get outputs in one call, sharing the arrays above
        self.exchange = instance.stepper(
            self.input_names, self.output_names + self.diagnostic_names, self.inputs, self.outputs, self.starts
        )

    def diagnostics(self) -> list[float]:
        n = len(self.output_names)
        return [self.outputs[n + i] for i in range(len(self.diagnostic_names))]


@dataclass(frozen=True)
class Transform:
    """SSP-style linear transformation ``target = factor * source + offset`` (a connection)."""

    factor: float = 1.0
    offset: float = 0.0

    def __call__(self, x: float) -> float:
        return self.factor * x + self.offset


#: what :meth:`CoupledSystem.save` returns: the FMUs' saved states and the bookkeeping
RollbackToken = tuple[list[Any], dict[str, float]]

_BOOKKEEPING = (
    "q",
    "v",
    "a",
    "a_prev",
    "v_prev",
    "p",
    "F",
    "q_end",
    "v_end",
    "a_end",
    "p_end",
    "F_end",
    "q_fluid",
    "v_fluid",
    "work_fluid",
    "work_structure",
    "gross_work",
    "dissipated",
    "impulse_fluid",
    "impulse_structure",
    "rho_end",
)


class CoupledSystem:
    """Fluid side, optional structure side, the three connections and the tick grid."""

    gross_work: float  #: the gross work of the gas on the piston so far, sum |F dq| (set with the bookkeeping)

    def __init__(
        self,
        fluid: Side,
        structure: Side | None,
        connections: dict,
        t_start: float,
        H: float,
        linear_hold: bool = True,
        has_acceleration: bool = True,
        t_end: float | None = None,
        dissipation: float = 0.0,
    ) -> None:
        self.fluid, self.structure = fluid, structure
        #: c of a structure whose damper's energy the master integrates (``dissipated``); 0: it does not
        self.dissipation = float(dissipation)
        self.t_start, self.H = float(t_start), float(H)
        self.H_prev = self.H  #: the step before the current one (they differ with an adaptive step)
        self.grid = TimeGrid(t_start, H, t_end)
        self.linear_hold = linear_hold
        self.has_acceleration = has_acceleration
        # a rigid tube has no force connection: zero force, zero work (the master records NaN force)
        self.to_force = connections.get("structure.force", Transform(0.0, 0.0))
        self.to_wall_q = connections.get("fluid.wall_displacement", Transform())
        self.to_wall_v = connections.get("fluid.wall_velocity", Transform())
        # the transforms as plain floats: the hot path reads them every step
        self._Ff, self._Fo = self.to_force.factor, self.to_force.offset
        self._qf, self._qo = self.to_wall_q.factor, self.to_wall_q.offset
        self._vf, self._vo = self.to_wall_v.factor, self.to_wall_v.offset
        for key in _BOOKKEEPING:
            setattr(self, key, 0.0)
        #: the fluid reports its force's mean over each step (the role ``mean_wall_pressure``)
        self.fluid_mean = MEAN_PRESSURE in fluid.output_names
        self._mean_at = fluid.output_names.index(MEAN_PRESSURE) if self.fluid_mean else 0
        #: the fluid reports the gas density at its wall (the role ``wall_density``): ``rho_end``
        self.fluid_density = WALL_DENSITY in fluid.output_names
        self._density_at = fluid.output_names.index(WALL_DENSITY) if self.fluid_density else 0
        self._fluid_exchange = fluid.exchange.step
        self._structure_exchange = structure.exchange.step if structure is not None else None
        self._structure_starts = getattr(structure, "starts", None)

    def time(self, n: int) -> float:
        """t_n = t_start + n H, never accumulated, and t_N = t_end exactly (:mod:`cosim.time_grid`)."""
        return self.grid.time(n)

    def step(self, n: int) -> float:
        """h_n with t_n + h_n == t_{n+1} exactly: the doStep size of coupling step n."""
        return self.grid.step(n)

    def force(self, p: float) -> float:
        return self._Ff * p + self._Fo

    # -- the two operations strategies use -----------------------------------------------------

    def advance_fluid(self, t0: float, h: float, q_end: float, v_end: float) -> float:
        fluid = self.fluid
        inputs = fluid.inputs
        inputs[0] = self._qf * q_end + self._qo
        inputs[1] = self._vf * v_end + self._vo
        out = self._fluid_exchange(t0, h)
        p = out[0]
        self.impulse_fluid += (self._Ff * out[self._mean_at] + self._Fo) * h
        self.rho_end = out[self._density_at]
        dq = q_end - self.q_fluid
        gas_work = self._Ff * 0.5 * (self.p_end + p) * dq  # the gas pressure's part; the offset is the ambient's
        self.work_fluid += gas_work + self._Fo * dq
        self.gross_work += abs(gas_work)
        self.p_end, self.q_fluid, self.v_fluid = p, q_end, v_end
        return p

    def advance_structure(self, t0: float, h: float, force_end: float) -> float:
        structure = self.structure
        structure.inputs[0] = force_end
        if self._structure_starts is not None:
            self._structure_starts[0] = self.F_end
        out = self._structure_exchange(t0, h)
        q = out[0]
        mean_force = 0.5 * (self.F_end + force_end) if self.linear_hold else force_end
        self.work_structure += mean_force * (q - self.q_end)
        self.impulse_structure += mean_force * h
        v = out[1]
        a = out[2] if self.has_acceleration else (v - self.v_end) / h
        if self.dissipation:
            self.dissipated += self.dissipation * 0.5 * (v * v + self.v_end * self.v_end) * h
        self.q_end, self.v_end, self.a_end, self.F_end = q, v, a, force_end
        return q

    # -- life cycle used by the master ---------------------------------------------------------

    def initialise(self, p0: float, q0: float, v0: float, a0: float, F0: float) -> None:
        """Interface state at t_start from the FMUs' initial outputs."""
        self.p = self.p_end = p0
        self.q = self.q_end = self.q_fluid = q0
        self.v = self.v_end = self.v_prev = self.v_fluid = v0
        self.a = self.a_end = self.a_prev = a0
        self.F = self.F_end = F0

    def commit(self) -> None:
        """The step is accepted: end values become the start values of the next step."""
        self.a_prev, self.v_prev = self.a, self.v
        self.q, self.v, self.a, self.p, self.F = self.q_end, self.v_end, self.a_end, self.p_end, self.F_end
        self.impulse_fluid = self.impulse_structure = 0.0

    @property
    def interface_energy(self) -> float:
        return self.work_structure - self.work_fluid

    # -- rollback ----------------------------------------------------------------------------

    def save(self) -> RollbackToken:
        """Save both FMUs and the bookkeeping; the token must be :meth:`free`-d."""
        states = [side.instance.get_state() for side in self._sides()]
        return states, {key: getattr(self, key) for key in _BOOKKEEPING}

    def restore(self, token: RollbackToken) -> None:
        states, book = token
        for side, state in zip(self._sides(), states):
            side.instance.set_state(state)
        for key, value in book.items():
            setattr(self, key, value)

    def free(self, token: RollbackToken) -> None:
        for side, state in zip(self._sides(), token[0]):
            side.instance.free_state(state)

    def _sides(self):
        return [self.fluid] + ([self.structure] if self.structure is not None else [])
