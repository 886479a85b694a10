"""Field snapshots of the fluid FMU, written to one HDF5 file.

Layout (K requested times, N real particles; every dataset has a fixed shape from the start)::

    /snapshots                    group, attrs: fmu, n_snapshots, n_particles, time_policy
    /snapshots/requested_time     (K,)   float64  the requested times [s], ascending
    /snapshots/time               (K,)   float64  the time each snapshot holds [s] (NaN: not taken)
    /snapshots/recorded           (K,)   bool     whether snapshot k holds data of the current run
    /snapshots/{x, rho, u, p, e}  (K, N) float64  particle position [m], density [kg/m3],
                                                  velocity [m/s], pressure [Pa],
                                                  specific internal energy [J/kg]
    /snapshots/{y, v}             (K, N) float64  the planar gas's (fsi_planar_fluid): its
                                                  position and velocity across the tube

``time_policy = "exact"``: the FMU cuts its integration at every requested time, so
``time[k] == requested_time[k]``.  Snapshot k lives at index k: a step that is rolled back and
repeated rewrites it, and restoring a state from before snapshot k marks it not recorded (and its
time NaN) until the run passes that time again — the file never holds duplicates or snapshots of
an abandoned branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .adapter_support import GasSolver, fmi_call, reject

FIELDS = ("x", "rho", "u", "p", "e")
#: the fields of a planar gas (fsi_planar_fluid)
PLANAR_FIELDS = ("x", "y", "rho", "u", "v", "p", "e")


def parse_snapshot_times(text: str, start_time: float) -> tuple[float, ...]:
    """Times from a string of numbers separated by commas and/or whitespace.

    Raises
    ------
    ValueError
        Naming the parameter, the value and what is allowed: finite numbers, strictly
        increasing, none before the start time.
    """
    allowed = (
        f"allowed values are finite numbers >= the start time {start_time!r}, strictly "
        "increasing, separated by commas or spaces"
    )
    tokens = text.replace(",", " ").split()
    try:
        times = tuple(float(t) for t in tokens)
    except ValueError:
        raise ValueError(f"parameter snapshot_times = {text!r} is not allowed: {allowed}") from None
    if any(not math.isfinite(t) or t < start_time for t in times) or any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError(f"parameter snapshot_times = {text!r} is not allowed: {allowed}")
    return times


@dataclass(frozen=True, eq=False)
class Snapshot:
    """One recorded field state (its arrays are read-only, so states can share it)."""

    time: float
    fields: Mapping[str, np.ndarray]

    @classmethod
    def of(cls, time: float, fields: Mapping[str, np.ndarray], names: Sequence[str] = FIELDS) -> "Snapshot":
        frozen = {}
        for name in names:
            array = np.array(fields[name], dtype=float)
            array.flags.writeable = False
            frozen[name] = array
        return cls(float(time), frozen)


class SnapshotFile:
    """The HDF5 file of one fluid FMU instance; keeps the file equal to a dict of snapshots.

    Parameters
    ----------
    path
        File to create (an existing file is replaced).
    requested_times
        The K snapshot times.
    n_particles
        N, the number of real particles.
    fields, fmu
        The fields each snapshot holds and the FMU writing them (attribute ``fmu``).
    """

    def __init__(
        self,
        path: str | Path,
        requested_times: Sequence[float],
        n_particles: int,
        fields: Sequence[str] = FIELDS,
        fmu: str = "fsi_fluid",
    ) -> None:
        import h5py

        self.path = Path(path)
        self.requested_times = tuple(requested_times)
        self.fields = tuple(fields)
        self._written: dict[int, Snapshot] = {}
        if self.path.parent and not self.path.parent.exists():
            raise ValueError(
                f"parameter snapshot_file = {str(path)!r} is not allowed: its folder "
                f"{str(self.path.parent)!r} does not exist"
            )
        k, n = len(self.requested_times), int(n_particles)
        self._file = h5py.File(self.path, "w")
        group = self._file.create_group("snapshots")
        group.attrs.update({"fmu": fmu, "n_snapshots": k, "n_particles": n, "time_policy": "exact"})
        group.create_dataset("requested_time", data=np.array(self.requested_times, dtype=float))
        group.create_dataset("time", data=np.full(k, np.nan))
        group.create_dataset("recorded", data=np.zeros(k, dtype=bool))
        for name in self.fields:
            group.create_dataset(name, shape=(k, n), dtype=float, fillvalue=np.nan)
        self._group = group
        self._file.flush()

    def synchronise(self, snapshots: Mapping[int, Snapshot]) -> None:
        """Make the file hold exactly ``snapshots`` (index -> snapshot); rewrite only what changed."""
        changed = False
        for index in range(len(self.requested_times)):
            want = snapshots.get(index)
            if self._written.get(index) is want:
                continue
            group = self._group
            if want is None:
                group["recorded"][index] = False
                group["time"][index] = np.nan
                for name in self.fields:
                    group[name][index, :] = np.nan
                self._written.pop(index, None)
            else:
                for name in self.fields:
                    group[name][index, :] = want.fields[name]
                group["time"][index] = want.time
                group["recorded"][index] = True
                self._written[index] = want
            changed = True
        if changed:
            self._file.flush()

    def close(self) -> None:
        if self._file is not None and self._file.id.valid:
            self._file.close()
        self._file = None


class SnapshotTaking:
    """The snapshots of a solver's adapter: parameters ``snapshot_times`` and ``snapshot_file``.

    The adapter calls :meth:`_open_snapshots` at fmi2ExitInitializationMode, integrates each
    doStep to every :meth:`_stops_within` it and calls :meth:`_take_due_snapshots` at each; its
    saved state holds ``self._snapshots`` (immutable snapshots, shared) and a restored one calls
    :meth:`_restore_snapshots`.  ``SNAPSHOT_FIELDS`` names the solver's fields it records.
    """

    SNAPSHOT_FIELDS: tuple[str, ...] = FIELDS
    _snapshot_times: tuple[float, ...] = ()
    _snapshots: dict[int, Snapshot] = {}
    _file: SnapshotFile | None = None
    # the adapter's: its parameters, name, clock and solver
    snapshot_times: str
    snapshot_file: str
    modelName: str
    _start_time: float
    _solver: GasSolver | None

    def _built_solver(self) -> GasSolver:
        assert self._solver is not None, "snapshots are taken of a built solver"
        return self._solver

    def _open_snapshots(self, where: str) -> None:
        self._snapshot_times = parse_snapshot_times(self.snapshot_times, self._start_time)
        if self._snapshot_times and not self.snapshot_file:
            reject(
                self,
                f"{where}: parameter snapshot_file = '' is not allowed when snapshot_times is "
                "set: allowed is the path of the HDF5 file to write",
            )
        if self.snapshot_file:
            n = self._built_solver().fields()["x"].size
            self._file = SnapshotFile(self.snapshot_file, self._snapshot_times, n, self.SNAPSHOT_FIELDS, self.modelName)
        self._snapshots = {}
        self._take_due_snapshots()

    def _stops_within(self, t_start: float, t_end: float) -> list[float]:
        """Solver times to integrate to within (t_start, t_end]: the snapshot times, then t_end."""
        inner = [t - self._start_time for t in self._snapshot_times]
        return [t for t in inner if t_start < t < t_end] + [t_end]

    def _take_due_snapshots(self) -> None:
        solver = self._built_solver()
        solver_time = solver.t
        for index, t in enumerate(self._snapshot_times):
            if index not in self._snapshots and t - self._start_time == solver_time:
                self._snapshots[index] = Snapshot.of(t, solver.fields(), self.SNAPSHOT_FIELDS)
        if self._file is not None:
            self._file.synchronise(self._snapshots)

    def _restore_snapshots(self, snapshots: Mapping[int, Snapshot]) -> None:
        self._snapshots = dict(snapshots)
        if self._file is not None:
            self._file.synchronise(self._snapshots)

    @fmi_call()
    def terminate(self) -> None:
        if self._file is not None:
            self._file.synchronise(self._snapshots)
            self._file.close()
            self._file = None
