"""An FMU instance's log: what it said, kept for error messages, and written out when logging is on.

Logging is off by default (``loggingOn = false`` at instantiation): FMUs from other tools log every
FMI call when it is on, which costs time and buries the cause of a failure under a call trace.
Whatever an FMU logs anyway is kept in two short ring buffers — the latest messages, and the
latest of status Warning or worse — so that an error names the FMU's own words and its status
(:meth:`InstanceLog.recent_lines`). Messages are formatted only when they are shown: a chatty FMU
costs one tuple per message.

By default an FMU that declares FMI's status categories (:data:`STATUS_CATEGORIES`) has just those
enabled, so that it reports its warnings and errors (some FMUs, pythonfmu's among them, drop every
message while logging is off) but not its call trace; one that declares none has logging off.
With :class:`LogSettings` ``on``, the FMU is instantiated with ``loggingOn = true`` (FMI: all
categories) or, when ``categories`` are given, has them enabled by ``fmi2SetDebugLogging`` /
``fmi3SetDebugLogging``; every message then also goes to ``sink`` (a callable taking one line).
"""

from __future__ import annotations

import collections
import itertools
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Callable, Iterable, Protocol

STATUS_NAMES = {
    "2.0": ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"),
    "3.0": ("fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal"),
}
WARNING = 1
KEPT = 8  #: messages kept in each ring buffer
#: the categories FMI 2.0 and 3.0 recommend for messages by status (enabled by default)
STATUS_CATEGORIES = ("logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logStatusPending")

#: a category or message as an FMU's callback hands it over (bytes from C, str from Python)
LogText = bytes | str | None
#: one kept message: ``(sequence number, status, category, message)``
LogEntry = tuple[int, int, LogText, LogText]


class LogsCategories(Protocol):
    """What :meth:`FMULogFile.for_run` reads of a side's plan: its log categories (None: off)."""

    @property
    def log_categories(self) -> tuple[str, ...] | None: ...


@dataclass(frozen=True)
class LogSettings:
    """Whether an instance logs, which categories (empty: all), and where each line goes."""

    on: bool = False
    categories: tuple[str, ...] = ()
    sink: Callable[[str], None] | None = field(default=None, compare=False)


def debug_logging(settings: LogSettings, declared: Iterable[str]) -> tuple[bool, tuple[str, ...]]:
    """``(loggingOn at instantiation, categories to enable right after)`` for an FMU declaring the
    log categories ``declared``. Only "all categories" instantiates with logging on: an FMU told
    ``loggingOn = true`` logs everything until ``fmi2SetDebugLogging`` narrows it."""
    if settings.on and not settings.categories:
        return True, ()
    wanted = settings.categories if settings.on else tuple(c for c in declared if c in STATUS_CATEGORIES)
    return False, tuple(wanted)


def status_name(version: str, status: int | str) -> str:
    names = STATUS_NAMES[version]
    return names[status] if isinstance(status, int) and 0 <= status < len(names) else str(status)


class InstanceLog:
    """The messages of one instance: two ring buffers, and the sink when logging is on."""

    _sequence = itertools.count()

    def __init__(self, instance_name: str, version: str, settings: LogSettings) -> None:
        self.instance_name, self.version = instance_name, version
        self.recent: collections.deque[LogEntry] = collections.deque(maxlen=KEPT)
        self.problems: collections.deque[LogEntry] = collections.deque(maxlen=KEPT)
        self.count = 0
        self.sink = settings.sink if settings.on else None

    def add(self, status: int, category: LogText, message: LogText) -> None:
        entry = (next(self._sequence), status, category, message)
        self.count += 1
        self.recent.append(entry)
        if status >= WARNING:
            self.problems.append(entry)
        if self.sink is not None:
            self.sink(f"{self.instance_name} {self._format(entry)}")

    def _format(self, entry: LogEntry) -> str:
        _, status, category, message = entry
        text = (message or b"").decode("utf-8", "replace").strip() if isinstance(message, bytes) else str(message)
        cat = (category or b"").decode("utf-8", "replace") if isinstance(category, bytes) else str(category or "")
        return f"[{status_name(self.version, status)}] {cat}: {text}"

    def recent_lines(self) -> list[str]:
        """The latest messages of status Warning or worse and the latest of any status, oldest first."""
        entries = {entry[0]: entry for entry in itertools.chain(self.problems, self.recent)}
        return [self._format(entries[key]) for key in sorted(entries)]

    def omitted(self) -> int:
        """How many messages :meth:`recent_lines` leaves out."""
        return self.count - len({entry[0] for entry in itertools.chain(self.problems, self.recent)})


class FMULogFile:
    """``<results>.fmu.log``: one line per FMU message, for a run that turns FMU logging on."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.lines = 0
        self._file: IO[str] | None = open(path, "w", encoding="utf-8") if path is not None else None  # noqa: SIM115

    @classmethod
    def for_run(cls, results_path: str | os.PathLike[str], sides: Iterable[LogsCategories]) -> FMULogFile:
        """The log file of a run whose ``sides`` (plans with ``log_categories``) log; none when none does."""
        wanted = any(side.log_categories is not None for side in sides)
        return cls(Path(str(results_path) + ".fmu.log") if wanted else None)

    def settings(self, categories: Iterable[str] | None) -> LogSettings:
        """An instance's :class:`LogSettings`: ``categories`` None (off), ``()`` (all) or names."""
        if categories is None or self._file is None:
            return LogSettings()
        return LogSettings(on=True, categories=tuple(categories), sink=self._write)

    def _write(self, line: str) -> None:
        self.lines += 1
        assert self._file is not None, "a closed FMU log file was written to"
        self._file.write(line + "\n")

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
