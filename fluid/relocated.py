"""Forwarding of the compiled functions a module used to define to the kernel module that now
holds them (``from fluid.neighbours import build_pairs`` keeps working)."""

from __future__ import annotations

import importlib
from typing import Any


def forward(module: str, kernel_module: str, name: str) -> Any:
    """For a module's ``__getattr__``: ``name`` from ``fluid.<kernel_module>`` (importing that
    imports numba), or AttributeError; dunder names are never forwarded (``from m import x``
    looks up ``m.__path__``)."""
    if not name.startswith("__"):
        source = importlib.import_module(f"{__package__}.{kernel_module}")
        if hasattr(source, name):
            return getattr(source, name)
    raise AttributeError(f"module {module!r} has no attribute {name!r}")
