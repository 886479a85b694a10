"""The words a study's tables and plots use for its axes and errors, instead of column names."""

from __future__ import annotations

from typing import Any

#: error measure -> what it is, for titles
ERROR_WORDS = {
    "piston_max": "the largest piston displacement error",
    "piston_l2": "the RMS piston displacement error",
    "interface_energy": "the interface energy the coupling creates",
    "rho_l1": "the density error (L1)",
    "u_l1": "the velocity error (L1)",
    "p_l1": "the pressure error (L1)",
}

#: scenario key of an axis -> (words, symbol, unit)
AXIS_WORDS = {
    "coupling.step": ("coupling step", "H", "s"),
    "fluid.n_particles": ("number of particles", "N", ""),
    "end_time": ("end time", "t_end", "s"),
}


def axis_words(key: str) -> tuple[str, str, str]:
    """``(words, symbol, unit)`` of an axis' scenario key; a tolerance is a tolerance, any other key
    is named by its last part."""
    if key in AXIS_WORDS:
        return AXIS_WORDS[key]
    last = key.rsplit(".", 1)[-1]
    if "tolerance" in last:
        return "tolerance", "tol", ""
    return last.replace("_", " "), last, ""


def value_text(key: str, value: Any) -> str:
    """``H = 1.2e-05 s``: an axis value (a YAML value: a number, else shown as text) with its symbol
    and unit."""
    _, symbol, unit = axis_words(key)
    try:
        number = f"{float(value):g}"
    except (TypeError, ValueError):
        number = str(value)
    return f"{symbol} = {number}{f' {unit}' if unit else ''}"


def resolution_text(key: str, h: float, resolution: str) -> str:
    """The axis value of a resolution h (``resolution`` 'count': h = 1 / value)."""
    return value_text(key, h if resolution == "step" else round(1.0 / h, 6))
