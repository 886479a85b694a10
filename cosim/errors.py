"""Exceptions of the master; each carries a message a user can act on."""

from __future__ import annotations

from typing import Iterable


class CosimError(Exception):
    """Base class: any failure the CLI reports as a one-paragraph message and a non-zero exit."""


class ScenarioError(CosimError):
    """A scenario has one or more problems; ``problems`` holds one line per problem."""

    def __init__(self, problems: Iterable[str], source: str = "scenario") -> None:
        self.problems = list(problems)
        self.source = source
        n = len(self.problems)
        head = f"{source}: {n} problem{'s' if n != 1 else ''}"
        super().__init__(head + "\n" + "\n".join(f"  - {p}" for p in self.problems))


class FMUCallError(CosimError):
    """An FMI call failed (status Discard/Error/Fatal or an exception inside the FMU)."""

    def __init__(
        self,
        instance: str,
        call: str,
        time: float | None,
        status: str,
        log_lines: Iterable[str],
        detail: str = "",
        omitted: int = 0,
        logging_on: bool = False,
    ) -> None:
        self.instance, self.call, self.time, self.status = instance, call, time, status
        self.log_lines = list(log_lines)
        where = f"at t = {time:.9g} s" if time is not None else "before the first step"
        msg = f"FMU '{instance}': {call} returned {status} {where}"
        if detail:
            msg += f" ({detail})"
        if self.log_lines:
            earlier = f"; {omitted} earlier message(s) not shown" if omitted else ""
            msg += (
                f"\n  the FMU's latest messages (its warnings and errors, then its last messages{earlier}):\n"
                + "\n".join(f"    {line}" for line in self.log_lines)
            )
        else:
            msg += "\n  (the FMU logged nothing"
            msg += ")" if logging_on else "; FMU logging is off: output.fmu_log or --fmu-log turns it on)"
        super().__init__(msg)


class CapabilityError(CosimError):
    """A strategy needs something an FMU does not declare; raised before the first step."""


class DivergenceError(CosimError):
    """The coupled solution became non-finite or exceeded a guard bound; the run was stopped."""


class ResultsFileExists(CosimError):
    """Refusing to overwrite an existing results file."""
