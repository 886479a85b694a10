"""Scenario-schema nodes of a scene: effect maps that must be named, parameter roles, the mode.

An effect map has no default: a scene that leaves ``fluid.effects`` or ``structure.effects`` out
is told which effects exist (one line, with an example) instead of silently getting a set it did
not ask for.  Inside a map every effect is a :class:`~cosim.spec.Toggle`: absent,
``false`` or ``null`` is off; ``true`` or a mapping of its parameters is on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..scene import COUPLING_MODES, PARAMETER_ROLES, STRUCTURE_EFFECTS
from ..spec import ABSENT, Absent, Problems, Scalar, Section, Toggle


class _MustName:
    """Default of an effect map: not a value, a request to name the effects."""

    def __repr__(self) -> str:
        return "required (an effect not named is not computed)"


MUST_NAME = _MustName()


@dataclass(frozen=True)
class EffectMap(Section):
    """A :class:`Section` of effect toggles that must be given, listing what exists when it is not."""

    example: str = ""

    def check(self, value: Any, path: str, problems: Problems) -> dict[str, Any] | Absent:
        if value is MUST_NAME:
            problems.add(
                path,
                f"missing; a scene names the effects it computes, an effect not named is not "
                f"computed. Available: {', '.join(self.fields)}; e.g. {self.example}, or {{}} for none",
            )
            return ABSENT
        return super().check(value, path, problems)


def named_effects(section: Section, example: str, doc: str) -> EffectMap:
    """``section``'s effect toggles as a map that must be named."""
    return EffectMap(dict(section.fields), default=MUST_NAME, doc=doc, example=example)


def structure_effects_section() -> EffectMap:
    """``structure.effects``: one toggle per :data:`STRUCTURE_EFFECTS` entry, with its options."""
    fields = {
        name: Toggle(Section(dict(cls.options), doc=cls.summary), doc=cls.summary)
        for name, cls in STRUCTURE_EFFECTS.items()
    }
    return EffectMap(
        fields,
        default=MUST_NAME,
        example="{spring: {stiffness: 1.0e5}, damping: {coefficient: 0.01}}",
        doc="structure effects to compute (cosim.scene.STRUCTURE_EFFECTS); one not named is zero",
    )


PARAMETER_NAMES = Section(
    {
        **{
            role: Scalar(str, ABSENT, f"the FMU's parameter for the role '{role}'", nonempty=True)
            for role in PARAMETER_ROLES
        },
        "mass": Scalar(
            str,
            ABSENT,
            "the FMU's parameter holding the structure's mass, read, never set (its value in "
            "structure.parameters, else the FMU's start value): the kinetic energy m v^2 / 2 of "
            "an FMU that reports none, and the added-mass ratio; default: 'mass' when "
            "structure.parameters sets a parameter of that name",
            nonempty=True,
        ),
    },
    default={},
    doc="a foreign FMU's parameter names for the roles the structure effects set (a role not mapped is not "
    "set: the FMU's own parameters stand), and for its mass",
)

COUPLING_MODE = Scalar(
    str,
    ABSENT,
    "two_way (default with a piston): gas and piston act on each other; one_way: "
    "the gas pushes the piston, the wall stays fixed for the gas; none (default "
    "without a piston): rigid walls, no structure FMU",
    choices=tuple(COUPLING_MODES),
)
