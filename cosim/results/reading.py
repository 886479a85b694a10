"""Reading results files back: plots, studies, the API, ``cosim export``."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import CosimError
from .writer import ENERGY, ENERGY_DERIVED, INTERFACE


class ResultsFileError(CosimError):
    """A file that is not a readable cosim results file."""


def units_of(dataset: h5py.Dataset) -> str:
    """A dataset's unit: its ``units`` attribute, or ``unit`` in files written before ``units``."""
    attrs = dataset.attrs
    value = attrs.get("units", attrs.get("unit", ""))
    return value.decode() if isinstance(value, bytes) else str(value)


def open_results(path: str | os.PathLike[str]) -> h5py.File:
    """A cosim run's results file, open for reading; :class:`ResultsFileError` naming why not
    (no such file, not HDF5, another HDF5 file such as a study's table)."""
    path = Path(path)
    if not path.is_file():
        partial = path.with_name(path.name + ".partial")
        hint = f" (a run writing it has {partial.name} beside it)" if partial.exists() else ""
        raise ResultsFileError(f"{path}: no such file{hint}")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ResultsFileError(f"{path}: not a readable HDF5 file ({' '.join(str(exc).split())[:160]})") from None
    if "scenario_yaml" not in f.attrs:
        kind = "a study's table (cosim study)" if "runs" in f else "an HDF5 file without a scenario_yaml attribute"
        f.close()
        raise ResultsFileError(f"{path}: not the results of a cosim run: {kind}; allowed: a file written by cosim run")
    return f


def read_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Load a results file into plain dicts of numpy arrays (plots, studies, tests)."""
    attrs: dict[str, Any] = {}
    out: dict[str, Any] = {"attrs": attrs}
    with open_results(path) as f:
        for key, value in f.attrs.items():
            attrs[key] = value.decode() if isinstance(value, bytes) else value

        def visit(name: str, obj: object) -> None:
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]

        f.visititems(visit)
    return out


#: the groups ``cosim export`` writes, in their column order (they share the recorded steps)
EXPORTED = (("interface", INTERFACE), ("energy", ENERGY + tuple(ENERGY_DERIVED)))


def export_csv(path: str | os.PathLike[str], out: str | os.PathLike[str]) -> int:
    """Write a run's interface history (``/interface`` and ``/energy``, one row per recorded step) as
    CSV with a header ``name [unit]``; return the number of rows."""
    with open_results(path) as f:
        missing = [group for group, _ in EXPORTED if group not in f]
        if missing:
            raise ValueError(f"{path}: no {', '.join('/' + g for g in missing)} group; not a cosim results file")
        columns: list[np.ndarray] = []
        header: list[str] = []
        for group, names in EXPORTED:
            for name in names:
                if group == "energy" and name == "time":
                    continue  # the same recorded steps as /interface/time
                ds = f[group][name]
                unit = units_of(ds)
                header.append(f"{name} [{unit}]" if unit else name)
                columns.append(ds[()])
    rows = len(columns[0])
    with open(out, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(zip(*(column.tolist() for column in columns)))
    return rows
