"""Error measures of one run against the study's reference.

Definitions (the study's README section states the same):

- **L1 error of a fluid field** q in {rho, u, p} at a snapshot: the particle mean
  ``mean_i |q_i - q_ref(x_i)|`` over the run's real particles, ``fluid.verification.l1_error`` — the
  fluid package's own verification metric, so the study's numbers and the fluid package's tables
  are the same quantity. The reference is evaluated at the run's particle positions: exactly for
  the Riemann solution (Toro ch. 4), by linear interpolation between the reference's particles
  otherwise. ``rho_l1`` (etc.) without a time is the mean over the snapshots compared.
- **Piston displacement error** (the structure's q of eq. (28)): on the study's common time grid
  ``t_k = t_start + k H_max`` (H_max the largest coupling step of the study, so every run's own
  ticks contain it when the steps divide each other and no run is interpolated), ``e_k = q(t_k) -
  q_ref(t_k)``; ``piston_max_m = max_k |e_k|``, ``piston_l2_m = sqrt(mean_k e_k^2)`` — the
  discrete L2 norm over time normalised by the duration (an RMS, in metres). An adaptive run
  (``coupling.step_control``) is compared at its own communication points instead, the reference
  interpolated there (:func:`_own_points_error`).
- **Interface energy error**: the energy the coupling created at the interface by the end of the
  run, ``|W_S - W_F|`` (Piperno & Farhat 2001; ``cosim.coupled``). An exact coupling creates none,
  so its reference value is 0 whatever the study's reference; ``interface_energy_rel`` divides it
  by the fluid's work on the piston; ``interface_energy_max_J`` is its largest value over the run.
"""

from __future__ import annotations

import math

import numpy as np

from fluid.arrays import FloatArray
from fluid.verification import l1_error

from .reference import Reference, ResultsData, is_coupled

FIELDS = ("rho", "u", "p")


def common_time_grid(t_start: float, t_end: float, step: float) -> FloatArray:
    """``t_start + k step`` for k = 0 .. floor((t_end - t_start) / step) (ticks, never accumulated)."""
    n = int(math.floor((t_end - t_start) / step * (1.0 + 1e-12)))
    return t_start + np.arange(n + 1) * step


def snapshot_label(time: float) -> str:
    """Column suffix of a snapshot: ``@0.743ms``."""
    return f"@{time * 1e3:.6g}ms"


def _own_points_error(t: FloatArray, q: FloatArray, reference: Reference, t_grid: FloatArray) -> dict[str, float]:
    """An adaptive run's displacement error at its own communication points inside the grid's span
    (the reference interpolated there), as a fixed-step run's is at the grid's, which are its own:
    interpolating a run with steps longer than the grid's would count the interpolation as error.
    The RMS is over time (trapezoids on the run's unequal steps)."""
    inside = (t >= t_grid[0] - 1e-15) & (t <= t_grid[-1] + 1e-15)
    t, q = t[inside], q[inside]
    q_ref = reference.displacement(t)
    assert q_ref is not None, "run_errors compares displacements only with a reference that has them"
    keep = np.isfinite(q_ref)
    t, e = t[keep], q[keep] - q_ref[keep]
    duration = t[-1] - t[0]
    mean_square = float(np.sum(0.5 * (e[1:] ** 2 + e[:-1] ** 2) * np.diff(t)) / duration) if duration > 0 else 0.0
    return {"piston_max_m": float(np.max(np.abs(e))), "piston_l2_m": math.sqrt(mean_square)}


def run_errors(data: ResultsData, reference: Reference | None, t_grid: FloatArray) -> dict[str, float]:
    """Errors of one run (a :func:`cosim.results.read_results` dict) against ``reference``."""
    out: dict[str, float] = {}
    energy = data.get("energy/interface_energy")
    if energy is not None and len(energy) and is_coupled(data):
        work = data["energy/fluid_work"][-1]
        out["interface_energy_error_J"] = float(abs(energy[-1]))
        out["interface_energy_max_J"] = float(np.max(np.abs(energy)))
        out["interface_energy_rel"] = float(abs(energy[-1]) / abs(work)) if work else math.nan
    if reference is None:
        return out
    q_ref = reference.displacement(t_grid) if is_coupled(data) else None
    if q_ref is not None and "interface/displacement" in data:
        t, q = data["interface/time"], data["interface/displacement"]
        inside = (t_grid <= t[-1] + 1e-15) & np.isfinite(q_ref)
        if inside.any() and t[-1] >= t_grid[-1] - 1e-15:
            if "step_control/step" in data:
                out.update(_own_points_error(t, q, reference, t_grid))
            else:
                e = np.interp(t_grid[inside], t, q) - q_ref[inside]
                out["piston_max_m"] = float(np.max(np.abs(e)))
                out["piston_l2_m"] = float(math.sqrt(np.mean(e**2)))
            scale = float(np.max(np.abs(q_ref[inside])))
            out["piston_max_rel"] = out["piston_max_m"] / scale if scale > 0 else math.nan
    if "fluid/time" in data:
        per_field: dict[str, list[float]] = {f: [] for f in FIELDS}
        for k, ts in enumerate(np.atleast_1d(data["fluid/time"])):
            x = np.asarray(data["fluid/x"][k], dtype=float)
            exact = reference.fields(float(ts), x)
            if exact is None:
                continue
            for f in FIELDS:
                if f not in exact:  # a Richardson reference may leave a field out
                    continue
                value = l1_error(data[f"fluid/{f}"][k], exact[f])
                out[f"{f}_l1{snapshot_label(float(ts))}"] = value
                per_field[f].append(value)
        for f, values in per_field.items():
            if values:
                out[f"{f}_l1"] = float(np.mean(values))
    return out
