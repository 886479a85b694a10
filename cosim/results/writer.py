"""Writing a run's results file: series appended row by row, the outcome recorded by
:meth:`ResultsWriter.finish` (the layout and the conventions: :mod:`cosim.results`)."""

from __future__ import annotations

import datetime
import errno
import itertools
import json
import os
import re
import time
from pathlib import Path
from types import TracebackType
from typing import Callable, Iterable, Literal, Mapping, Sequence

import h5py
import numpy as np
from numpy.typing import ArrayLike

from .target import ResultsIOError, ResultsTarget, SpaceGuard, os_error

INTERFACE = (
    "time",
    "displacement",
    "velocity",
    "acceleration",
    "pressure",
    "force",
    "fluid_displacement",
    "fluid_velocity",
)
ENERGY = ("time", "fluid_work", "structure_work")
#: the interface energy (Piperno & Farhat): the energy the coupling created, W_S − W_F
#: a derived dataset: a function of a flushed block's columns
Derive = Callable[[Mapping[str, np.ndarray]], np.ndarray]
ENERGY_DERIVED: dict[str, Derive] = {"interface_energy": lambda c: c["structure_work"] - c["fluid_work"]}
#: the structure's energies as the master accounts them (cosim.structure_energy)
STRUCTURE_ENERGY = ("time", "kinetic", "potential", "dissipated")
#: the recorded fields of a fluid snapshot (y and v: a planar gas only)
SNAPSHOT_FIELDS = ("x", "y", "rho", "u", "v", "p", "e")
UNITS = {
    "time": "s",
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s2",
    "pressure": "Pa",
    "force": "N",
    "fluid_displacement": "m",
    "fluid_velocity": "m/s",
    "fluid_work": "J",
    "structure_work": "J",
    "interface_energy": "J",
    "kinetic": "J",
    "potential": "J",
    "dissipated": "J",
    "x": "m",
    "y": "m",
    "rho": "kg/m3",
    "u": "m/s",
    "v": "m/s",
    "p": "Pa",
    "e": "J/kg",
    "system_energy": "J",
    "balance_error": "J",
    "fluid_time_integration": "J",
    "wall_pressure_mismatch": "J",
    "structure_time_integration": "J",
    "ambient_mismatch": "J",
    "particle": "1",
    "iterations": "1",
    "converged": "1",
    "step": "1",
    "iteration": "1",
    "relaxation": "1",
    "residual_displacement": "m",
    "residual_velocity": "m/s",
    "residual_force": "N",
}


#: bytes HDF5 writes per dataset at most beyond its rows when a block is flushed (one new chunk)
CHUNK_BYTES = 4096 * 8
#: metadata HDF5 may write with a flush (object headers, chunk indices, the superblock)
METADATA_BYTES = 256 * 1024


class Series:
    """A group of equal-length resizable datasets, appended row by row through a memory buffer.

    ``derived`` maps extra dataset names to functions of the appended columns (a dict of arrays),
    evaluated per flushed block: what can be computed from the row need not be put in it on the
    master's hot path. ``units`` gives the units of names :data:`UNITS` does not know (an FMU's
    outputs).
    """

    def __init__(
        self,
        group: h5py.Group,
        names: Iterable[str],
        units: Mapping[str, str] | None = None,
        derived: Mapping[str, Derive] | None = None,
    ) -> None:
        self.names = tuple(names)
        self.derived = dict(derived or {})
        self.group = group
        self._rows: list[Sequence[float]] = []
        self.append = self._rows.append  #: append(row): one row, a sequence of len(names) numbers
        units = dict(UNITS, **(units or {}))
        # the datasets stay open: HDF5 writes their chunks at the file's flush, whose failure is raised
        # (a dataset closed as its Python object goes writes them then, and only prints a failure)
        self.datasets: dict[str, h5py.Dataset] = {}
        for name in self.names + tuple(self.derived):
            ds = self.datasets[name] = group.create_dataset(
                name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(CHUNK_BYTES // 8,)
            )
            ds.attrs["units"] = units.get(name, "")
        if "time" in self.names:
            group["time"].make_scale("time")
            for name in self.names + tuple(self.derived):
                if name != "time":
                    group[name].dims[0].attach_scale(group["time"])

    def extend(self, rows: Iterable[Sequence[float]]) -> None:
        self._rows.extend(rows)

    @property
    def pending_bytes(self) -> int:
        """What the next :meth:`flush` writes at most: its rows, one new chunk per dataset."""
        width = len(self.names) + len(self.derived)
        return len(self._rows) * width * 8 + width * CHUNK_BYTES if self._rows else 0

    def drop(self) -> None:
        """Forget the buffered rows (after an I/O fault: they cannot be written)."""
        self._rows.clear()

    def truncate(self, n_rows: int) -> None:
        """Cut every dataset back to ``n_rows`` (the rows of the last flush that reached the file)."""
        for ds in self.datasets.values():
            ds.resize((n_rows,))

    @property
    def n_rows(self) -> int:
        return self.datasets[self.names[0]].shape[0]

    def flush(self) -> None:
        if not self._rows:
            return
        # fromiter over the flattened rows converts about twice as fast as np.asarray(list of tuples)
        n_rows, width = len(self._rows), len(self.names)
        block = np.fromiter(itertools.chain.from_iterable(self._rows), dtype="f8", count=n_rows * width).reshape(
            n_rows, width
        )
        self._rows.clear()  # in place: the master holds the bound append
        columns = dict(zip(self.names, np.ascontiguousarray(block.T)))  # contiguous: h5py writes 2x faster
        for name, derive in self.derived.items():
            columns[name] = derive(columns)
        for name, column in columns.items():
            ds = self.datasets[name]
            n = ds.shape[0]
            ds.resize((n + n_rows,))
            ds[n:] = column


class ResultsWriter:
    """Creates the temporary file of a claimed :class:`ResultsTarget` (``complete=False``),
    appends series, and :meth:`finish` records the outcome and moves the file onto its target."""

    def __init__(self, target: ResultsTarget, flush_seconds: float = 2.0) -> None:
        self.target = target
        self.path = target.path  #: where the file is once the run has ended
        self.series: dict[str, Series] = {}
        self.flush_seconds = flush_seconds
        self.fault: ResultsIOError | None = None  #: the I/O fault that stopped the writer
        self.file: h5py.File | None = None
        self._committed_rows: dict[str, int] = {}
        self.space = SpaceGuard(target.partial, target.path)
        try:
            self.file = h5py.File(target.partial, "w")
            self._fd = self.file.id.get_vfd_handle()
            self._inode = os.fstat(self._fd).st_ino
            self.file.attrs["complete"] = False
            self.file.attrs["reason"] = "running"
            self.file.attrs["created"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
            self.file.flush()
        except (OSError, RuntimeError) as exc:
            self.space.give_back()
            if self.file is not None:
                self._close_quietly()
            target.partial.unlink(missing_ok=True)
            raise ResultsIOError(target.path, _h5_os_error(exc), f"creating {target.partial.name}") from None
        self._last_flush = time.monotonic()

    @property
    def _open(self) -> h5py.File:
        """The file being written (:meth:`finish` closes it and sets :attr:`file` to None)."""
        assert self.file is not None, f"results file {self.path}: written after the run's end"
        return self.file

    def set_attrs(self, **attrs: object) -> None:
        """Root attributes (dicts and lists as JSON). After an I/O fault they are still tried (they
        are small, and the reserve is free) but a failure is not raised again."""
        for key, value in attrs.items():
            if isinstance(value, (dict, list, tuple)):
                value = json.dumps(value)
            if self.fault is not None:
                try:
                    self._open.attrs[key] = value
                except (OSError, RuntimeError):
                    pass
                continue
            with self.writing():
                self._open.attrs[key] = value

    def add_series(
        self,
        group_path: str,
        names: Iterable[str],
        derived: Mapping[str, Derive] | None = None,
        units: Mapping[str, str] | None = None,
    ) -> Series:
        with self.writing():
            series = Series(self._open.require_group(group_path), names, units=units, derived=derived)
        self.series[group_path] = series
        self._committed_rows[group_path] = 0
        return series

    def maybe_flush(self) -> None:
        """Flush when ``flush_seconds`` have passed since the last flush (cheap to call often)."""
        if time.monotonic() - self._last_flush >= self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows; an I/O fault stops the writer and raises :class:`ResultsIOError`."""
        if self.fault is not None:
            for series in self.series.values():
                series.drop()
            return
        needed = METADATA_BYTES + sum(series.pending_bytes for series in self.series.values())
        with self.writing(needed):
            for series in self.series.values():
                series.flush()
            self._open.flush()
        self._committed_rows = {key: series.n_rows for key, series in self.series.items()}
        self._last_flush = time.monotonic()

    def add_snapshots(self, times: ArrayLike, fields: Mapping[str, ArrayLike]) -> None:
        """``/fluid/time`` (n), ``/fluid/particle`` and ``/fluid/<field>`` (n x particles), with both
        dimension scales attached."""
        if self.fault is not None:
            return
        arrays = {name: np.asarray(data, dtype="f8") for name, data in fields.items()}
        needed = METADATA_BYTES + sum(a.nbytes for a in arrays.values())
        with self.writing(needed):
            group = self._open.require_group("fluid")
            for name in list(group):
                del group[name]
            n_particles = next(iter(arrays.values())).shape[1] if arrays else 0
            scales = {"time": np.asarray(times, dtype="f8"), "particle": np.arange(n_particles, dtype="f8")}
            for name, data in scales.items():
                ds = group.create_dataset(name, data=data)
                ds.attrs["units"] = UNITS[name]
                ds.make_scale(name)
            for name, data in arrays.items():
                ds = group.create_dataset(name, data=data)
                ds.attrs["units"] = UNITS.get(name, "")
                ds.dims[0].attach_scale(group["time"])
                ds.dims[1].attach_scale(group["particle"])
            self._open.flush()

    def finish(self, complete: bool, reason: str) -> Path:
        """End the run's file, whatever ended the run: flush, record ``complete`` and ``reason``,
        close, move the file onto its target and release the lock. Safe to call twice (the second
        call does nothing). Raises :class:`ResultsIOError` when the end itself fails (after doing
        all it can: the lock is released, the reason names the fault)."""
        if self.file is None:
            return self.path
        failure = None
        try:
            self.flush()
        except ResultsIOError as exc:
            failure = exc
        self.space.give_back()  # the reserve is for what follows
        if failure is not None:
            complete, reason = False, f"{reason}; then {failure}" if reason != "running" else str(failure)
        try:
            try:
                self.file.attrs["complete"] = bool(complete)
                self.file.attrs["reason"] = reason
            finally:
                self.file.close()
        except (OSError, RuntimeError) as exc:
            failure = failure or ResultsIOError(self.path, _h5_os_error(exc), f"closing {self.target.partial.name}")
        self.file = None
        try:
            self.target.commit()
        except ResultsIOError as exc:
            failure = failure or exc
        finally:
            self.target.release()
        if failure is not None:
            # a fault that stopped the run was raised when it happened; what the end adds is its cost
            raise self.fault.then(failure) if self.fault is not None and failure is not self.fault else failure
        return self.path

    def _close_quietly(self) -> None:
        try:
            self._open.close()
        except (OSError, RuntimeError):
            pass
        self.file = None

    def writing(self, nbytes: int = METADATA_BYTES) -> "_Writing":
        """``with writer.writing(n):`` around a direct write to :attr:`file` of at most ``n`` bytes:
        the checks before it, an I/O failure in it turned into the writer's fault."""
        return _Writing(self, nbytes)

    def _check_before_write(self, nbytes: int) -> None:
        """The file is still ours at its path, and ``nbytes`` more fit."""
        try:
            here = os.stat(self.target.partial).st_ino
        except FileNotFoundError:
            here = None
        if here != self._inode:
            raise ResultsIOError(
                self.path, os_error(errno.ENOENT), f"{self.target.partial} was removed during the run, or its folder"
            )
        self.space.check(nbytes, os.fstat(self._fd).st_size)

    def _stop(self, fault: ResultsIOError) -> ResultsIOError:
        """Record the fault, give the reserve back and keep only the rows that reached the file."""
        self.fault = fault
        self.space.give_back()
        for key, series in self.series.items():
            series.drop()
            try:
                series.truncate(self._committed_rows.get(key, 0))
            except (OSError, RuntimeError, ValueError):
                pass  # a file HDF5 cannot write any more keeps what it has
        return fault


class _Writing:
    """Context of one write to the file: checks before, turns any failure into the writer's fault."""

    def __init__(self, writer: ResultsWriter, nbytes: int) -> None:
        self.writer, self.nbytes = writer, nbytes

    def __enter__(self) -> None:
        writer = self.writer
        if writer.fault is not None:
            raise writer.fault
        try:
            writer._check_before_write(self.nbytes)
        except ResultsIOError as fault:
            raise writer._stop(fault) from None

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> Literal[False]:
        if exc is None or not isinstance(exc, (OSError, RuntimeError)) or isinstance(exc, ResultsIOError):
            return False
        raise self.writer._stop(ResultsIOError(self.writer.path, _h5_os_error(exc))) from None


def _h5_os_error(exc: Exception) -> OSError | str:
    """The OS error inside an h5py exception (``errno = 28, error message = '...'``), else its text."""
    if isinstance(exc, OSError) and exc.errno is not None:
        return os_error(exc.errno)  # the system's text: HDF5's own runs over several lines
    found = re.search(r"errno = (\d+)", str(exc))
    if found:
        return os_error(int(found.group(1)))
    return " ".join(str(exc).split())[:200]
