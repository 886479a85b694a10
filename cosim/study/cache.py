"""The run cache: one folder per run key, ``results.h5`` and ``metrics.json``.

A run is cached as soon as it finishes, so an interrupted study resumes where it stopped and an
unchanged study reruns nothing. Entries are written atomically (a temporary name, then
``os.replace``) and ``metrics.json`` goes last: an entry without it never counts.

What is cached: runs that completed, and runs that failed with a :class:`~cosim.errors.CosimError`
(divergence, an FMU error, no convergence: the same scenario fails the same way again; rerun
them with ``retry_failed``). A crash of the worker process is not cached.

Each entry records the fingerprint of the solver sources it ran with (:func:`code_fingerprint`);
a hit made with other sources is *stale*: reported, and rerun only with ``rerun_stale`` (the key
itself is the scenario and the FMUs, so a change elsewhere does not silently discard a long study).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

_SOURCE_PACKAGES = ("fluid", "structure", "fmus", "cosim")
_NOT_RUN_CODE = ("cosim/study", "cosim/plots.py", "cosim/cli.py")


def code_fingerprint() -> str:
    """SHA-256 over the Python sources a run executes (the solvers, the FMU adapters, the master)."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for package in _SOURCE_PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            rel = path.relative_to(root).as_posix()
            if rel.startswith(_NOT_RUN_CODE):
                continue
            digest.update(rel.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


class RunCache:
    """``folder/<key>/{results.h5, metrics.json}``."""

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        self.folder = Path(folder)

    def entry(self, key: str) -> Path:
        return self.folder / key

    def results_path(self, key: str) -> Path:
        return self.entry(key) / "results.h5"

    def load(self, key: str) -> dict[str, Any] | None:
        """The cached metrics of ``key``, or None."""
        path = self.entry(key) / "metrics.json"
        try:
            metrics = json.loads(path.read_text())
        except (OSError, ValueError):
            return None
        if metrics.get("key") != key:
            return None
        if metrics.get("has_results") and not self.results_path(key).is_file():
            return None
        return metrics

    def store(self, outcome: dict[str, Any]) -> dict[str, Any]:
        """Write the outcome's results bytes and metrics; return the metrics as stored."""
        key = outcome["key"]
        entry = self.entry(key)
        entry.mkdir(parents=True, exist_ok=True)
        metrics = {k: v for k, v in outcome.items() if k != "results"}
        results = outcome.get("results")
        metrics["has_results"] = results is not None
        if results is not None:
            _atomic_write(self.results_path(key), results)
        _atomic_write(entry / "metrics.json", json.dumps(metrics, indent=1, default=_jsonable).encode())
        return metrics


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _jsonable(value: object) -> object:
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")
