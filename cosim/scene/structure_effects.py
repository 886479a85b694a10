"""Structure-side effects of a scene (registry :data:`STRUCTURE_EFFECTS`).

The structure of eq. (28) of the seed paper, m q'' + c q' + k q + k3 q^3 = F, with the force of
the gas on the piston F = -A (p - p_ambient).  The terms of the structure are effects the scene
names in ``structure.effects`` with their parameters:

- ``spring``: k q + k3 q^3 (linear when k3 = 0: the builtin FMU then steps without Newton);
- ``damping``: c q'.

The third structure-side term, the ambient pressure behind the piston (the offset of the force
connection), is the piston's: ``piston.ambient_pressure``, a required key (0 for vacuum).

An effect that is not named is zero: its FMU parameters are set to 0 (the builtin FMU's own
defaults, c = 0.01 kg/s and k = 1e5 N/m, never apply silently).  An effect's
parameters reach an FMU through *parameter roles*: the builtin FMU's names ``stiffness``,
``stiffness_cubic``, ``damping``; a foreign FMU maps them to its own names with
``structure.parameter_names`` (like ``structure.variables`` for the interface).  A role a
foreign FMU does not map is not set: the FMU's own parameters (``structure.parameters``) stand,
and ``cosim plan`` and the run say so.
"""

from __future__ import annotations

from typing import ClassVar

from ..spec import REQUIRED, Scalar

#: the structure FMU parameters the effects set (the builtin FMU's names)
PARAMETER_ROLES = ("stiffness", "stiffness_cubic", "damping")


class StructureEffect:
    """Base class: ``options`` are the effect's parameters (schema nodes), ``roles`` maps an
    option to the FMU parameter role it sets."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    options: ClassVar[dict] = {}
    roles: ClassVar[dict] = {}

    @classmethod
    def fmu_parameters(cls, params: dict | None) -> dict:
        """``{role: value}`` for the FMU: the named values, or 0 for every role when off."""
        if params is None:
            return {role: 0.0 for role in cls.roles.values()}
        return {role: float(params[option]) for option, role in cls.roles.items()}


class Spring(StructureEffect):
    """Restoring force k q + k3 q^3 of eq. (28) (k3 = 0: linear)."""

    name = "spring"
    summary = "restoring force k q + k3 q^3 (linear when stiffness_cubic = 0)"
    options = {
        "stiffness": Scalar(float, REQUIRED, "k, linear stiffness", low=0.0, unit="N/m"),
        "stiffness_cubic": Scalar(float, 0.0, "k3 of k q + k3 q^3 (> 0 hardens, < 0 softens)", unit="N/m3"),
    }
    roles = {"stiffness": "stiffness", "stiffness_cubic": "stiffness_cubic"}


class Damping(StructureEffect):
    """Viscous damping force c q' of eq. (28)."""

    name = "damping"
    summary = "viscous damping force c q'"
    options = {"coefficient": Scalar(float, REQUIRED, "c, damping coefficient", low=0.0, unit="kg/s")}
    roles = {"coefficient": "damping"}


#: effect name -> class
STRUCTURE_EFFECTS = {cls.name: cls for cls in (Spring, Damping)}
