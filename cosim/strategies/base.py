"""What every coupling strategy is: options as data, declared requirements, one ``step`` method.

A strategy advances the coupled system over one coupling step ``[t_n, t_{n+1}]`` through the
operations of a :class:`cosim.coupled.CoupledSystem` (advance the fluid with a wall motion,
advance the structure with a force, save/restore both). It never touches FMI or files, so an
implicit strategy that iterates with rollback is one more class in the registry and the
master does not change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ..coupled import CoupledSystem
from ..spec import Scalar


@dataclass(frozen=True)
class Requirements:
    """What a strategy needs from an FMU; checked against its *declared* capability flags."""

    state_saving: bool = False  #: canGetAndSetFMUstate (fmi2GetFMUstate/fmi2SetFMUstate)
    variable_steps: bool = False  #: canHandleVariableCommunicationStepSize
    input_derivatives: bool = False  #: canInterpolateInputs (fmi2SetRealInputDerivatives)

    FLAGS: ClassVar[dict] = {
        "state_saving": "canGetAndSetFMUstate",
        "variable_steps": "canHandleVariableCommunicationStepSize",
        "input_derivatives": "canInterpolateInputs",
    }

    def missing(self, capabilities: dict) -> list[str]:
        """Declared flags this requirement needs but ``capabilities`` lacks."""
        return [flag for need, flag in self.FLAGS.items() if getattr(self, need) and not capabilities.get(flag)]


PREDICTOR = Scalar(
    str,
    "none",
    "structural predictor of the wall motion given to the fluid",
    choices=("none", "first_order", "second_order"),
)


@dataclass(frozen=True)
class InterfaceDefect:
    """What a coupling step left inconsistent at its end ``t_{n+1}`` (structure coordinates):
    the input of :mod:`cosim.coupling_error`."""

    velocity: float  #: the wall velocity the fluid was given minus the structure's velocity [m/s]
    force: float  #: the force the structure was given minus the force the fluid made [N]
    #: the mean over the step of the structure's force minus the fluid's curved force, per unit of
    #: the force's second difference over the step: 1/12 for a force ramped linearly over the step
    chord_bias: float = 1.0 / 12.0
    #: the mean over the step of the wall velocity the fluid was given minus the structure's curved
    #: one, per unit of the velocity's second difference, for a fluid moving its wall linearly in
    #: velocity between the points it is given: 1/12 for one fluid step per coupling step
    wall_chord_bias: float = 1.0 / 12.0


class Strategy:
    """Base class. Subclasses set ``name``, ``summary``, ``options`` and implement :meth:`step`.

    ``options`` maps each option key (read from the scenario's ``coupling`` section) to its
    :class:`~cosim.spec.Scalar`, so the scenario schema and ``cosim plan`` list them.
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    options: ClassVar[dict] = {}

    def __init__(self, **options: Any) -> None:
        unknown = set(options) - set(self.options)
        if unknown:
            raise TypeError(f"{self.name}: unknown option(s) {sorted(unknown)}; allowed: {sorted(self.options)}")
        for key, spec in self.options.items():
            setattr(self, key, options.get(key, spec.default))

    def requirements(self, side: str) -> Requirements:
        """Requirements on the FMU of ``side`` (``"fluid"`` or ``"structure"``)."""
        return Requirements()

    def start(self, system: CoupledSystem) -> None:
        """Called once after initialisation, before the first step."""

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        """Advance both sides from tick ``n`` to ``n + 1``; return per-step extras to record."""
        raise NotImplementedError

    def interface_defect(self, system: CoupledSystem) -> InterfaceDefect | None:
        """The step's defect, called after :meth:`step` and before the master commits it; None
        for a strategy that couples nothing. This one is an explicit scheme's: the wall velocity the
        fluid was given (the predictor's) against the structure's corrected one, and the force the
        structure was given (a held or lagged force) against the fluid's at the step's end."""
        return InterfaceDefect(system.v_fluid - system.v_end, system.F_end - system.force(system.p_end))
