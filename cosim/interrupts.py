"""Stopping cleanly on SIGINT (Ctrl-C) and SIGTERM (what a cluster scheduler sends).

A Python signal handler runs in the main thread at the next bytecode boundary, wherever that is.
While an FMU call is under way that is often inside the FMU: the fluid FMU's ``doStep`` is Python
embedded in C (pythonfmu), and an exception raised there reaches pythonfmu as fmi2Fatal. So the
master must never let a handler raise while FMUs are loaded. Two modes:

- :func:`stop_on_signals` (the ``cosim`` command, a study worker): SIGINT and SIGTERM raise
  :class:`Interrupted` at once, so every ``finally`` runs (temporary files, child processes) —
  for code that loads no FMU;
- :func:`deferred` (the master while its FMUs are loaded, clean-up paths): the handler only records
  the signal and where it landed; the master calls :meth:`Deferral.check` between FMI calls and
  steps, which raises :class:`Interrupted` there. A signal recorded but not consumed by a check is
  delivered again when the block ends (``deliver=True``), once the previous handlers are back.

Handlers can only be installed from the main thread; elsewhere both are no-ops (a signal then
behaves as the process's handlers say). A signal that was ignored when a block started (``nohup``,
a background job of a non-interactive shell) stays ignored. :class:`Interrupted` is a
``KeyboardInterrupt``, so code that handles Ctrl-C handles SIGTERM the same way; the CLI exits with
``128 + signal number`` (130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from pathlib import Path
from types import FrameType
from typing import Callable, Iterator, NoReturn

SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: frames of the files of cosim/fmi/ are the master's FMI call sites: a frame outside the master
#: called from one is FMU code (pythonfmu runs the FMU's Python on the caller's thread, so its
#: frames stack on ours)
_CALL_SITES = str(Path(__file__).with_name("fmi")) + os.sep
_MASTER_DIR = str(Path(__file__).parent) + os.sep


class Interrupted(KeyboardInterrupt):
    """The process received ``signum``; ``landed_in`` says where the main thread was then."""

    def __init__(self, signum: int, landed_in: str = "") -> None:
        super().__init__(signum, landed_in)
        self.signum, self.landed_in = int(signum), landed_in

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_status(self) -> int:
        return 128 + self.signum

    def __str__(self) -> str:
        return f"interrupted ({self.signal_name})"


def signal_name_of(exc: BaseException) -> str:
    """``SIGTERM`` for an :class:`Interrupted` by SIGTERM; ``SIGINT`` for any other KeyboardInterrupt."""
    return exc.signal_name if isinstance(exc, Interrupted) else "SIGINT"


def where(frame: FrameType | None) -> str:
    """Where a signal landed: ``FMU <file>:<function> (innermost <file>:<function>)`` when the main
    thread was inside an FMU call (a frame called from ``cosim/fmi/``), else ``master <file>:<function>``."""
    if frame is None:
        return "outside Python code"
    chain: list[FrameType] = []  # innermost first
    while frame is not None:
        if (
            frame.f_code.co_filename.startswith(_CALL_SITES)
            and chain
            and not chain[-1].f_code.co_filename.startswith(_MASTER_DIR)
        ):
            entry = " > ".join(_label(f) for f in reversed(chain[-2:]))
            return f"FMU {entry} (innermost {_label(chain[0])})"
        chain.append(frame)
        frame = frame.f_back
    return f"master {_label(chain[0])}"


def _label(frame: FrameType) -> str:
    path = Path(frame.f_code.co_filename)
    return f"{path.parent.name}/{path.name}:{frame.f_code.co_name}"


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def _handlers(handler: Callable[[int, FrameType | None], object]) -> Iterator[bool]:
    """Install ``handler`` for SIGINT and SIGTERM (except where ignored); restore the previous ones."""
    if not _in_main_thread():
        yield False
        return
    previous: dict[signal.Signals, Callable[[int, FrameType | None], object] | int | None] = {}
    try:
        for signum in SIGNALS:
            old = signal.getsignal(signum)
            if old is not signal.SIG_IGN:
                previous[signum] = signal.signal(signum, handler)
        yield True
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old if old is not None else signal.SIG_DFL)


def _raise_interrupted(signum: int, frame: FrameType | None) -> NoReturn:
    raise Interrupted(signum, where(frame))


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Interrupted` in the main thread within this block."""
    with _handlers(_raise_interrupted):
        yield


class Deferral:
    """The first signal received in a :func:`deferred` block (``signum`` 0: none)."""

    def __init__(self) -> None:
        self.signum = 0
        self.landed_in = ""
        self.consumed = False

    def record(self, signum: int, frame: FrameType | None) -> None:
        if not self.signum:
            self.signum, self.landed_in = signum, where(frame)

    def check(self) -> None:
        """Raise :class:`Interrupted` if a signal was received (the master calls this between FMI calls)."""
        if self.signum:
            self.consumed = True
            raise Interrupted(self.signum, self.landed_in)


@contextlib.contextmanager
def deferred(deliver: bool = True) -> Iterator[Deferral]:
    """Within the block SIGINT and SIGTERM only record themselves on the yielded :class:`Deferral`.

    With ``deliver``, a signal that no :meth:`Deferral.check` turned into :class:`Interrupted` is
    raised again after the previous handlers are restored (it was deferred, not dropped).
    """
    deferral = Deferral()
    try:
        with _handlers(deferral.record):
            yield deferral
    finally:
        if deliver and deferral.signum and not deferral.consumed:
            signal.raise_signal(deferral.signum)
