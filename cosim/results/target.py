"""Where a run's results file goes: checked before compute, claimed by a lock, written under a
temporary name beside it and moved onto it when the run ends, however it ends.

:class:`ResultsTarget` is made before anything is built: it refuses a path that cannot take a
file (a folder, a parent that is a file, a folder this user cannot write, an existing file without
``overwrite``) and a path another run is writing (the lock names that run: pid, host, start
time). The run writes ``<name>.partial`` beside the target; :meth:`ResultsTarget.commit` moves it
onto the target at the end, so an old file survives until the new run has ended.

The lock is ``<name>.lock``, held with ``flock``: the kernel drops it when its process dies, so
the file a killed run leaves is recognised as stale and taken over. Disk space is watched by
:class:`SpaceGuard`: a write that would not fit (with a margin) is refused before HDF5 sees a
failed write, and a ballast file reserved at the start is given back when a write fails
regardless, so the file can still record how the run ended.
"""

from __future__ import annotations

import datetime
import errno
import fcntl
import json
import logging
import os
import resource
import socket
import sys
from pathlib import Path
from typing import Any, overload

from ..errors import CosimError, ResultsFileExists

LOCK_SUFFIX = ".lock"
PARTIAL_SUFFIX = ".partial"
BALLAST_SUFFIX = ".reserve"
log = logging.getLogger(__name__)
#: space kept free for the end of a run (attributes, the summary, HDF5 metadata), held as a
#: ballast file beside the results while the run writes
RESERVE_BYTES = 4 * 2**20


class ResultsPathError(CosimError):
    """The output path cannot take a results file; raised before anything is built."""


class ResultsLocked(CosimError):
    """Another run is writing the same results file."""


class ResultsIOError(CosimError):
    """Writing the results failed (disk full, file or folder removed, permission lost)."""

    def __init__(self, path: str | os.PathLike[str], error: OSError | str, detail: str = "") -> None:
        self.path = Path(path)
        self.errno = error.errno if isinstance(error, OSError) else None
        text = error if isinstance(error, str) else _os_error_text(error)
        self.text = f"{text}{f' ({detail})' if detail else ''}"  #: the message without the path
        super().__init__(f"results file {self.path}: {self.text}")

    def then(self, later: ResultsIOError) -> ResultsIOError:
        """This fault followed by a later one (the first is the cause, the later tells what it cost)."""
        return ResultsIOError(self.path, f"{self.text}; then {later.text}")


def _os_error_text(error: OSError) -> str:
    if error.errno is not None and error.strerror:
        return f"[Errno {error.errno}] {error.strerror}"
    return str(error)


def os_error(code: int) -> OSError:
    """The ``OSError`` of an errno code, with the system's text (``[Errno 28] No space left on device``)."""
    return OSError(code, os.strerror(code))


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """``path`` if it can take a results file; else :class:`ResultsPathError` naming why."""
    path = Path(path)
    if path.name in ("", ".", "..") or path.is_dir():
        raise ResultsPathError(f"results path {path}: is a folder; allowed: a file path, e.g. {path / 'run.h5'}")
    if path.exists() and not path.is_file():
        raise ResultsPathError(f"results path {path}: exists and is not a regular file; allowed: a file path")
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise ResultsPathError(
            f"results path {path}: {folder} is a file, not a folder; allowed: a path whose parents are folders"
        )
    if not os.access(folder, os.W_OK | os.X_OK, effective_ids=os.access in os.supports_effective_ids):
        denied = _os_error_text(os_error(errno.EACCES))
        raise ResultsPathError(
            f"results path {path}: cannot write in {folder} ({denied}); allowed: a folder this user can write"
        )
    return path


def refuse_overwrite(path: Path, overwrite: bool) -> None:
    """Raise unless ``path`` is free or ``overwrite`` is set."""
    if path.exists() and not overwrite:
        stem, n = path.stem, 2
        while path.with_name(f"{stem}-{n}{path.suffix}").exists():
            n += 1
        raise ResultsFileExists(
            f"results file {path} exists; not overwriting it. Pass --overwrite to replace it, "
            f"or -o {path.with_name(f'{stem}-{n}{path.suffix}')} to write another file"
        )


def _process_start() -> str:
    """This process's start time (ISO, UTC), from the kernel when it tells, else now."""
    try:
        with open("/proc/self/stat") as handle:
            ticks = int(handle.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/stat") as handle:
            boot = next(int(line.split()[1]) for line in handle if line.startswith("btime"))
        started = boot + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, StopIteration):
        started = datetime.datetime.now().timestamp()
    return datetime.datetime.fromtimestamp(started, datetime.timezone.utc).isoformat(timespec="seconds")


class OutputLock:
    """An exclusive ``flock`` on ``<results>.lock``, whose content names the holder."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = None
        self.took_over: dict[str, Any] | None = None  #: the holder of a stale lock file this lock replaced, if any

    @classmethod
    def acquire(cls, results: Path) -> OutputLock:
        lock = cls(results.with_name(results.name + LOCK_SUFFIX))
        lock._acquire(results)
        return lock

    def _acquire(self, results: Path) -> None:
        for _ in range(10):  # the holder may release between our open and our flock: open again
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ResultsPathError(
                    f"results path {results}: cannot create the lock {self.path} ({_os_error_text(exc)})"
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _read_holder(fd)
                os.close(fd)
                raise ResultsLocked(
                    f"results file {results} is being written by another run ({holder}); "
                    f"wait for it to end, or write elsewhere with -o"
                ) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # locked a file its holder had just removed
                os.close(fd)
                continue
            previous = _read_holder(fd, default=None)
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps(holder_record()).encode())
            self._fd, self.took_over = fd, previous
            return
        raise ResultsLocked(f"results file {results}: its lock {self.path} keeps changing hands")

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            self.path.unlink()
        except OSError:
            pass  # a folder removed or made read-only: the lock dies with the descriptor anyway
        os.close(self._fd)
        self._fd = None


def holder_record() -> dict[str, int | str]:
    return {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": _process_start(),
        "command": " ".join(sys.argv)[:300],
    }


@overload
def _read_holder(fd: int) -> str: ...
@overload
def _read_holder(fd: int, default: None) -> dict[str, Any] | None: ...
def _read_holder(fd: int, default: str | None = "holder unknown") -> str | dict[str, Any] | None:
    try:
        data = json.loads(os.pread(fd, 4096, 0).decode() or "null")
    except (OSError, ValueError):
        data = None
    if not isinstance(data, dict):
        return default
    if default is None:
        return data
    return f"pid {data.get('pid')} on {data.get('host')}, started {data.get('started')}"


class SpaceGuard:
    """Refuses a write that would not fit in the file system (or the file size limit) with
    :data:`RESERVE_BYTES` to spare, and holds that reserve as a ballast file to give back if a
    write fails regardless (another program filled the disk)."""

    def __init__(self, partial: Path, path: Path) -> None:
        self.partial, self.path = partial, path  # the file written, the one named in messages
        self.ballast = partial.with_name(partial.name + BALLAST_SUFFIX)
        self._reserve()

    def _reserve(self) -> None:
        try:
            fd = os.open(self.ballast, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            try:
                os.posix_fallocate(fd, 0, RESERVE_BYTES)
            finally:
                os.close(fd)
        except OSError as exc:
            self.ballast.unlink(missing_ok=True)
            raise ResultsIOError(
                self.path, exc, f"reserving {RESERVE_BYTES // 2**20} MiB for the end of the run"
            ) from None

    def check(self, nbytes: int, size_now: int) -> None:
        """Raise :class:`ResultsIOError` (ENOSPC or EFBIG) when ``nbytes`` more would not fit."""
        stat = os.statvfs(self.partial.parent)
        free = stat.f_bavail * stat.f_frsize
        if nbytes > free:
            raise ResultsIOError(
                self.path, os_error(errno.ENOSPC), f"{free} bytes free, the next write needs about {nbytes}"
            )
        limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
        if limit != resource.RLIM_INFINITY and size_now + nbytes + RESERVE_BYTES > limit:
            raise ResultsIOError(
                self.path,
                os_error(errno.EFBIG),
                f"the file size limit is {limit} bytes, the file would reach {size_now + nbytes}",
            )

    def give_back(self) -> None:
        """Free the reserve: the end of the run writes into it."""
        self.ballast.unlink(missing_ok=True)


class ResultsTarget:
    """A claimed results path: checked, locked, with its temporary file's name beside it."""

    def __init__(self, path: str | os.PathLike[str], overwrite: bool = False) -> None:
        self.path = check_output_path(path)
        self.overwrite = overwrite
        refuse_overwrite(self.path, overwrite)
        self._created = _missing_folders(self.path.parent)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ResultsPathError(
                f"results path {self.path}: cannot create {self.path.parent} ({_os_error_text(exc)})"
            ) from None
        try:
            self.lock = OutputLock.acquire(self.path)
        except CosimError:
            self._remove_created()
            raise
        if self.lock.took_over is not None:
            held = self.lock.took_over
            log.warning(
                "took over the lock %s left by pid %s on %s (started %s): that run no longer holds it",
                self.lock.path,
                held.get("pid"),
                held.get("host"),
                held.get("started"),
            )
        self.partial = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.committed = False

    def check_space(self, nbytes: int) -> None:
        """Refuse a run whose results (``nbytes``, estimated) do not fit in the free space."""
        stat = os.statvfs(self.path.parent)
        free = stat.f_bavail * stat.f_frsize
        if nbytes + RESERVE_BYTES > free:
            raise ResultsIOError(
                self.path,
                os_error(errno.ENOSPC),
                f"the results need about {nbytes} bytes and {RESERVE_BYTES} to spare, {free} are free",
            )

    def commit(self) -> None:
        """Move the temporary file onto the target (the end of every run that created one)."""
        if self.committed:
            return
        if not self.overwrite and self.path.exists():
            raise ResultsIOError(
                self.path, os_error(errno.EEXIST), f"appeared during the run; the results are in {self.partial}"
            )
        try:
            os.replace(self.partial, self.path)
        except OSError as exc:
            kept = f"the results are in {self.partial}" if self.partial.exists() else "the results are lost"
            raise ResultsIOError(self.path, exc, f"moving {self.partial.name} onto it; {kept}") from None
        self.committed = True

    def release(self) -> None:
        """Drop the lock; remove the folders this target created if the run left nothing in them."""
        self.lock.release()
        if not self.committed and not self.partial.exists():
            self._remove_created()

    def _remove_created(self) -> None:
        for folder in reversed(self._created):
            try:
                folder.rmdir()
            except OSError:
                break


def _missing_folders(folder: Path) -> list[Path]:
    """The folders ``mkdir(parents=True)`` would create for ``folder``, outermost first."""
    missing: list[Path] = []
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    return missing[::-1]
