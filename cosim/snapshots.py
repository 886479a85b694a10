"""Merge the fluid FMU's snapshot file into the run's results file (``/fluid/...``).

The fluid FMU writes the particle fields at the requested times to its ``snapshot_file``
(``fmus.snapshots``): ``/snapshots/{time, recorded, x, rho, u, p, e}`` (snapshots x particles;
only rows with ``recorded`` true are taken). One group per snapshot ``/snapshots/<k>/{x, ...}``
with a ``time`` attribute is read too. Snapshots are ordered by
time and must share a particle count (a rolled-back step rewrites its snapshot, never appends).
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from .results import SNAPSHOT_FIELDS, ResultsWriter


def read_snapshot_file(path: str | os.PathLike[str]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    with h5py.File(path, "r") as f:
        root = f["snapshots"] if "snapshots" in f else f
        if "time" in root and isinstance(root["time"], h5py.Dataset):
            times = np.atleast_1d(root["time"][()])
            taken = root["recorded"][()].astype(bool) if "recorded" in root else np.isfinite(times)
            times = times[taken]
            fields = {name: np.atleast_2d(root[name][()])[taken] for name in SNAPSHOT_FIELDS if name in root}
        else:
            groups = [root[k] for k in root if isinstance(root[k], h5py.Group)]
            groups.sort(key=lambda g: float(g.attrs["time"]))
            times = np.array([float(g.attrs["time"]) for g in groups])
            fields = {
                name: np.array([g[name][()] for g in groups])
                for name in SNAPSHOT_FIELDS
                if groups and name in groups[0]
            }
    order = np.argsort(times, kind="stable")
    return times[order], {k: v[order] for k, v in fields.items()}


def merge_snapshots(writer: ResultsWriter, snapshot_file: str | os.PathLike[str] | None) -> int:
    """Copy the snapshots (if the file exists) into the results; return how many there were."""
    if not snapshot_file or not Path(snapshot_file).is_file():
        return 0
    times, fields = read_snapshot_file(snapshot_file)
    if len(times):
        writer.add_snapshots(times, fields)
    return len(times)
