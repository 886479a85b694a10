"""The structure's energies, with any structure FMU: from its energy outputs, else from its model.

The energy balance (:mod:`cosim.energy_balance`) needs the structure's kinetic energy ``KE``,
potential (spring) energy ``PE`` and the energy ``D`` its damper dissipated since the start. Each
comes from the FMU's own output where the scenario maps one (``structure.energies``; the builtin
FMU's ``kinetic_energy``, ``strain_energy``, ``damping_work``), else from the structure of eq.
(28) of the seed paper, ``m q'' + c q' + k (q - r) + k3 (q - r)^3 = F``, with the values the
master knows — the mass (``structure.parameter_names.mass``: the scenario's value, else the FMU's
start value), the stiffnesses and the damping coefficient the structure effects set through
``structure.parameter_names``, and ``r = structure.rest_position``:

- ``KE = m v^2 / 2``;
- ``PE = k (q - r)^2 / 2 + k3 (q - r)^4 / 4``;
- ``D = sum c (v_0^2 + v_1^2) / 2 h`` over every structure (sub-)step ``h`` (the trapezoidal rule
  on the velocities the FMU reports at the ends of its steps; :class:`cosim.coupled.CoupledSystem`
  accumulates it as ``dissipated``).

``q``, ``v`` are the FMU's own displacement and velocity (its axis and length unit: the
connections convert them, and the energy ``F q`` is the same in either frame). A term that can
come from neither is named, with what would provide it, in :attr:`StructureEnergy.missing`: the
balance then is not available and the run's summary says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Protocol, Sequence

#: the three energies, in the order every series and tuple here holds them
TERMS = ("kinetic", "potential", "dissipated")


class StructureMotion(Protocol):
    """What :meth:`StructureEnergy.meter` reads of the coupled system (:class:`cosim.coupled.CoupledSystem`)."""

    @property
    def q(self) -> float: ...
    @property
    def v(self) -> float: ...
    @property
    def dissipated(self) -> float: ...


@dataclass(frozen=True)
class StructureEnergy:
    """Where each term comes from: an FMU output, else the model values below."""

    outputs: Mapping[str, str]  #: term -> the FMU output it is read from
    mass: float | None = None
    stiffness: float | None = None
    stiffness_cubic: float = 0.0
    damping: float | None = None
    rest_position: float = 0.0
    sources: Mapping[str, str] = field(default_factory=dict)  #: term -> where it comes from, for the summary
    missing: tuple[str, ...] = ()  #: why a term cannot be had, with what would provide it

    @property
    def available(self) -> bool:
        return not self.missing

    @property
    def dissipation_coefficient(self) -> float:
        """``c`` when the master integrates the dissipated energy itself, else 0."""
        return 0.0 if "dissipated" in self.outputs or self.damping is None else self.damping

    def why_not(self) -> str:
        return "; ".join(self.missing)

    def meter(
        self, names: list[str], values: Sequence[float], system: StructureMotion
    ) -> Callable[[], tuple[float, float, float]]:
        """``() -> (KE, PE, D)`` now: ``values`` is the array the structure's outputs land in
        (``names`` in its order), ``system`` the coupled system (its ``q``, ``v``, ``dissipated``)."""
        if not self.available:
            raise ValueError(f"the structure's energy is not available: {self.why_not()}")

        def output(name: str) -> Callable[[], float]:
            i = names.index(name)
            return lambda: values[i]

        # the model's terms are read only for the energies the FMU does not report, whose figures are known
        m = self.mass if self.mass is not None else math.nan
        k = self.stiffness if self.stiffness is not None else math.nan
        k3, r = self.stiffness_cubic, self.rest_position
        model = {
            "kinetic": lambda: 0.5 * m * system.v**2,
            "potential": lambda: 0.5 * k * (system.q - r) ** 2 + 0.25 * k3 * (system.q - r) ** 4,
            "dissipated": lambda: system.dissipated,
        }
        kinetic, potential, dissipated = (
            output(self.outputs[term]) if term in self.outputs else model[term] for term in TERMS
        )
        return lambda: (kinetic(), potential(), dissipated())
