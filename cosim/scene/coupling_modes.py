"""How the two sides of a scene are coupled (registry :data:`COUPLING_MODES`).

- ``two_way``: the gas pushes the piston and the piston moves the gas's wall (the seed paper's
  fluid-structure interaction);
- ``one_way``: the gas pushes the piston, but the piston does not move the wall: the fluid sees a
  fixed wall at its initial position, the structure still gets the force.  The gas's work on
  the wall is then zero and the interface energy is all the structure's work — the energy a
  one-way coupling does not take from the gas;
- ``none``: rigid walls, the fluid alone: no structure FMU is built, loaded or instantiated.
"""

from __future__ import annotations

from typing import Any, ClassVar

from ..coupled import CoupledSystem, Transform


class OneWaySystem(CoupledSystem):
    """A :class:`~cosim.coupled.CoupledSystem` whose fluid wall stays where it started.

    Strategies are unchanged: whatever wall motion they ask the fluid for, the fluid is given
    wall displacement 0 and velocity 0 (its wall inputs, in its own coordinates), and the
    master's record of the wall motion the fluid was given (``q_fluid``, ``v_fluid``) stays 0.
    The wall connections carry nothing, so the master's initial wall inputs are 0 too.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.to_wall_q = self.to_wall_v = Transform(0.0, 0.0)

    def advance_fluid(self, t0: float, h: float, q_end: float, v_end: float) -> float:
        inputs = self.fluid.inputs
        inputs[0] = 0.0
        inputs[1] = 0.0
        p = self._fluid_exchange(t0, h)[0]
        self.p_end = p
        return p

    def initialise(self, p0: float, q0: float, v0: float, a0: float, F0: float) -> None:
        super().initialise(p0, q0, v0, a0, F0)
        self.q_fluid = self.v_fluid = 0.0


class CouplingMode:
    """Base class: what a mode needs and which coupled system it runs."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    needs_structure: ClassVar[bool] = True
    moves_wall: ClassVar[bool] = True
    system_class: ClassVar[type] = CoupledSystem


class TwoWay(CouplingMode):
    """Fluid and structure act on each other (the default with a piston)."""

    name = "two_way"
    summary = "the gas pushes the piston, the piston moves the gas's wall"


class OneWay(CouplingMode):
    """The fluid drives the structure; the structure does not move the fluid's wall."""

    name = "one_way"
    summary = "the gas pushes the piston; the wall stays at its initial position for the gas"
    moves_wall = False
    system_class = OneWaySystem


class NoCoupling(CouplingMode):
    """Rigid walls, the fluid alone (the default without a piston)."""

    name = "none"
    summary = "rigid walls: the fluid alone, no structure FMU built, loaded or instantiated"
    needs_structure = False
    moves_wall = False


#: mode name -> class
COUPLING_MODES = {cls.name: cls for cls in (TwoWay, OneWay, NoCoupling)}
