"""What every coupling strategy is: options as data, declared requirements, one ``step`` method.

A strategy advances the coupled system over one coupling step ``[t_n, t_{n+1}]`` through the
operations of a :class:`cosim.coupled.CoupledSystem` (advance the fluid with a wall motion,
advance the structure with a force, save/restore both). It never touches FMI or files, so an
implicit strategy that iterates with rollback is one more class in the registry and the
master does not change.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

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


PREDICTOR = Scalar(str, "none", "structural predictor of the wall motion given to the fluid",
                   choices=("none", "first_order", "second_order"))


class Strategy:
    """Base class. Subclasses set ``name``, ``summary``, ``options`` and implement :meth:`step`.

    ``options`` maps each option key (read from the scenario's ``coupling`` section) to its
    :class:`~cosim.spec.Scalar`, so the scenario schema and ``cosim plan`` list them.
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    options: ClassVar[dict] = {}

    def __init__(self, **options):
        unknown = set(options) - set(self.options)
        if unknown:
            raise TypeError(f"{self.name}: unknown option(s) {sorted(unknown)}; allowed: {sorted(self.options)}")
        for key, spec in self.options.items():
            setattr(self, key, options.get(key, spec.default))

    def requirements(self, side: str) -> Requirements:
        """Requirements on the FMU of ``side`` (``"fluid"`` or ``"structure"``)."""
        return Requirements()

    def start(self, system) -> None:
        """Called once after initialisation, before the first step."""

    def step(self, system, n: int) -> dict:
        """Advance both sides from tick ``n`` to ``n + 1``; return per-step extras to record."""
        raise NotImplementedError
