"""Reproducible FMU archives: same entries, same bytes."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import Mapping

#: The earliest time a zip entry can carry; fixed so that rebuilding never changes the bytes.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def write_reproducible_zip(destination: Path, entries: Mapping[str, bytes]) -> Path:
    """Write ``entries`` (archive name -> content) to ``destination`` in sorted order with fixed
    timestamps and permissions, atomically (a reader never sees a half-written FMU)."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    partial = destination.with_name(f".{destination.name}.{os.getpid()}.partial")
    try:
        with zipfile.ZipFile(partial, "w") as archive:
            for name in sorted(entries):
                if "\\" in name or name.startswith("/"):
                    raise ValueError(f"archive entry {name!r}: use relative paths with '/'")
                info = zipfile.ZipInfo(name, date_time=_ZIP_EPOCH)
                info.compress_type = zipfile.ZIP_DEFLATED
                executable = name.endswith((".so", ".dylib", ".dll"))
                info.external_attr = (0o755 if executable else 0o644) << 16
                info.create_system = 3  # unix, so the permissions above are honoured
                archive.writestr(info, entries[name], compresslevel=9)
        os.replace(partial, destination)
    finally:
        if partial.exists():
            partial.unlink()
    return destination


def read_zip(path: Path) -> dict[str, bytes]:
    """All file entries of a zip archive (directories skipped)."""
    with zipfile.ZipFile(path) as archive:
        return {info.filename: archive.read(info) for info in archive.infolist() if not info.is_dir()}
