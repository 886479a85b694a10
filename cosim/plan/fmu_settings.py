"""How each planned FMU is set up beyond its variables: input hold and ramped inputs, debug logging.

- The structure's force over a step (``structure.input_hold``): the builtin FMU ramps it itself
  (its ``force_interpolation`` parameter, set by the scenario rules); another FMU is given the
  force's time derivative over the step where it declares input interpolation (FMI 2.0
  ``canInterpolateInputs``, FMI 3.0 intermediate update), and that is its default then; otherwise
  it holds the force, the FMI default.
- FMU debug logging (``output.fmu_log``): off unless asked; ``all`` turns every category on, named
  categories go to the FMUs that declare them, and a category no FMU declares is refused.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

from ..errors import ScenarioError
from ..scenario import StructureSetup

if TYPE_CHECKING:  # build imports this module
    from .build import SidePlan
    from .unbuilt import PlanFMU


def input_hold(side: SidePlan, structure: StructureSetup, fmu: PlanFMU, force: str, notes: list[str]) -> None:
    """``side.input_hold`` and ``side.interpolated_inputs`` for the structure FMU ``fmu``, whose
    force input is ``force``; ``structure`` is the scenario's :class:`StructureSetup`."""
    given = structure.input_hold
    if structure.builtin:
        assert given is not None, "the scenario rules set input_hold for the builtin FMU"
        side.input_hold = given
        return
    why_not = fmu.interpolation_support(force)
    side.input_hold = given or ("linear" if why_not is None else "constant")
    if side.input_hold == "linear" and why_not is None:
        side.interpolated_inputs = [force]
    elif side.input_hold == "linear":
        notes.append(
            f"structure.input_hold 'linear' with FMU '{fmu.name}', which declares {why_not}: the master "
            f"gives {force} its value at the end of each step and assumes the FMU ramps to it from the "
            "previous value itself (the builtin FMU's convention); an FMU that follows FMI holds it over the "
            "step: 'constant'"
        )


def log_categories(requested: Sequence[str], sides: Sequence[SidePlan], notes: list[str]) -> None:
    """Each side's ``log_categories`` from ``output.fmu_log`` (``()``: off; ``all``: every category)."""
    if not requested:
        return
    if "all" in requested:
        for side in sides:
            side.log_categories = ()
        return
    unknown = [c for c in requested if not any(c in side.fmu.log_categories for side in sides)]
    if unknown:
        declared = "; ".join(
            f"the {s.label} FMU '{s.fmu.name}': {', '.join(s.fmu.log_categories) or 'none'}" for s in sides
        )
        raise ScenarioError(
            [
                f"output.fmu_log: {', '.join(map(repr, unknown))} is no log category of the FMUs; "
                f"allowed: 'all' or categories they declare ({declared})"
            ]
        )
    for side in sides:
        mine = tuple(c for c in requested if c in side.fmu.log_categories)
        if mine:
            side.log_categories = mine
        else:
            notes.append(
                f"output.fmu_log: the {side.label} FMU '{side.fmu.name}' declares none of "
                f"{', '.join(requested)}; its debug logging stays off"
            )
