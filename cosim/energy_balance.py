"""The energy balance of a piston run and the terms that explain its error.

The gas, the piston, its spring and damper and the constant ambient pressure behind it form a
closed system: its total energy

``E = A e_gas + KE + SE + D - F_amb (q - q_0)``

(``e_gas`` the gas's kinetic + internal energy per unit cross-section, output ``total_energy`` of
the fluid FMU; ``KE``, ``SE`` the piston's kinetic and spring energy, ``D`` the energy the damper
dissipated, ``/energy/structure`` of the results: the structure FMU's outputs, or the master's
from its mass, stiffness and damping (:mod:`cosim.structure_energy`) — the seed paper's eq. (28)
as an energy identity;
``F_amb`` the constant part (offset) of the force connection, so ``F_amb (q - q_0)`` is the work
of the ambient pressure on the piston) is constant in the exact solution. A run's balance error
``E(t) - E(0)`` is, exactly (every term is measured, none is fitted), the sum of

- ``fluid_time_integration`` = ``A (e_gas - e_gas(0) - w_wall)``: the gas's energy change minus
  the work the wall did on it (``w_wall``, fluid output ``wall_work``) — the SPH time
  integrator's own error;
- ``wall_pressure_mismatch`` = ``A w_wall + (W_F - F_amb dq_F)``: the energy the wall gave the
  gas minus the work the *reported* wall pressure did on the wall (``W_F`` the master's fluid
  work, eq. (28)'s load times the wall motion the fluid was given). Three things make it: the
  pressure the fluid FMU outputs (extrapolated to the wall) is not exactly the force its particles
  feel; the master knows that pressure only at communication points (trapezoidal rule over a
  step); and with the fluid FMU's default ``wall_motion = "linear"`` the wall's velocity inside a
  step is not the derivative of its position, so the gas receives ``int F v dt``, not ``int F dx``;
- ``interface_energy`` = ``W_S - W_F``: the energy the coupling scheme created (Piperno &
  Farhat 2001); zero for a converged implicit step;
- ``structure_time_integration`` = ``KE + SE + D - (KE + SE + D)(0) - W_S``: the structure
  integrator's error (HHT-alpha dissipates for alpha < 0);
- ``ambient_mismatch`` = ``F_amb (dq_F - dq)``: the interface energy counts the ambient force on
  the wall motion the fluid saw, the balance on the structure's own (zero once they agree).

The scale the error is judged against is the gross work of the gas pressure on the moving wall,
``sum_steps |dW_gas|`` with ``W_gas = W_F - F_amb q_F`` (the master's fluid work without the
ambient part): all the energy that crossed the interface, in either direction. It is the quantity
the fluid package states its wall consistency against (``tests/fluid/test_walls.py``: the work of
the extrapolated wall pressure equals the wall's work on the gas within 2 %) and the one Piperno &
Farhat measure the interface energy against. The gas's initial internal energy is far larger and
would hide any error; the net exchange can be near zero while much energy goes back and forth.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: a term of the balance: one number, or its history (an array)
Number = float | np.ndarray

#: the FMU outputs the balance needs: (results path, description)
NEEDED = {
    "diagnostics/fluid/total_energy": "the fluid FMU's total_energy",
    "diagnostics/fluid/wall_work": "the fluid FMU's wall_work",
    "energy/structure/kinetic": "the structure's kinetic energy",
    "energy/structure/potential": "the structure's potential energy",
    "energy/structure/dissipated": "the structure's dissipated energy",
    "interface/displacement": "the piston displacement",
    "interface/fluid_displacement": "the wall displacement given to the fluid",
    "energy/fluid_work": "the fluid work",
    "energy/structure_work": "the structure work",
}
#: the terms whose sum is the balance error, in the order the docs list them
CONTRIBUTORS = (
    "fluid_time_integration",
    "wall_pressure_mismatch",
    "interface_energy",
    "structure_time_integration",
    "ambient_mismatch",
)


def missing_outputs(series: dict) -> list[str]:
    """Descriptions of the outputs the balance needs and ``series`` lacks (empty: it can be computed)."""
    return [what for path, what in NEEDED.items() if path not in series]


def contributions(
    d_gas: Number,
    d_wall: Number,
    d_structure: Number,
    dq: Number,
    dq_fluid: Number,
    work_fluid: Number,
    work_structure: Number,
    ambient_force: float,
) -> dict[str, Number]:
    """Each term of :data:`CONTRIBUTORS` [J] from the changes since the start (numbers or arrays).

    ``d_gas = A (e_gas - e_gas(0))``, ``d_wall = A (w_wall - w_wall(0))``, ``d_structure`` the change of
    ``KE + SE + D``, ``dq``/``dq_fluid`` the structure's displacement and the one the fluid was given,
    ``work_fluid``/``work_structure`` the master's ``W_F``/``W_S`` since the start, ``ambient_force``
    ``F_amb``. The terms add up to the balance error ``d_gas + d_structure - F_amb dq``.
    """
    return {
        "fluid_time_integration": d_gas - d_wall,
        "wall_pressure_mismatch": d_wall + work_fluid - ambient_force * dq_fluid,
        "interface_energy": work_structure - work_fluid,
        "structure_time_integration": d_structure - work_structure,
        "ambient_mismatch": ambient_force * (dq_fluid - dq),
    }


def energy_balance(series: dict, area: float, ambient_force: float) -> dict:
    """Balance arrays from a run's recorded series (``{results path: array}``, equal lengths).

    Parameters
    ----------
    series : dict
        At least the paths of :data:`NEEDED`, each a 1-D array over the recorded steps (the first
        row at the start time).
    area : float
        Piston area ``A`` [m^2]: gas energies per unit cross-section times ``A`` are joules.
    ambient_force : float
        ``F_amb``, the offset of the force connection [N] (``+A p_amb`` for a piston at the left end).

    Returns
    -------
    dict
        ``total``, ``error`` and each of :data:`CONTRIBUTORS` as arrays [J] (:func:`contributions`);
        their sum equals ``error`` to round-off.
    """
    lacking = missing_outputs(series)
    if lacking:
        raise KeyError(f"the energy balance needs {', '.join(lacking)}")
    get = {path: np.asarray(series[path], dtype=float) for path in NEEDED}

    def change(path: str, scale: float = 1.0) -> np.ndarray:
        values = scale * get[path]
        return values - values[0]

    structure = get["energy/structure/kinetic"] + get["energy/structure/potential"] + get["energy/structure/dissipated"]
    gas, dq = area * get["diagnostics/fluid/total_energy"], change("interface/displacement")
    total = gas + structure - ambient_force * dq
    return {
        "total": total,
        "error": total - total[0],
        **contributions(
            gas - gas[0],
            change("diagnostics/fluid/wall_work", area),
            structure - structure[0],
            dq,
            change("interface/fluid_displacement"),
            change("energy/fluid_work"),
            change("energy/structure_work"),
            ambient_force,
        ),
    }


def gross_wall_work(series: dict, ambient_force: float) -> float:
    """``sum |d(W_F - F_amb q_F)|`` [J]: the gross work of the gas pressure on the moving wall."""
    gas_work = np.asarray(series["energy/fluid_work"], dtype=float) - ambient_force * np.asarray(
        series["interface/fluid_displacement"], dtype=float
    )
    return float(np.sum(np.abs(np.diff(gas_work))))


def summarise(balance: dict, scale: float) -> dict:
    """Final and largest error, relative to ``scale``, and each contributor's final and largest value."""
    error = balance["error"]
    largest = float(np.max(np.abs(error))) if error.size else 0.0
    out: dict[str, Any] = {
        "scale_J": scale,
        "error_J": float(error[-1]) if error.size else 0.0,
        "max_abs_error_J": largest,
        "relative_error": largest / scale if scale > 0 else float("nan"),
        "contributors_J": {},
        "contributors_max_abs_J": {},
    }
    for name in CONTRIBUTORS:
        values = balance[name]
        out["contributors_J"][name] = float(values[-1]) if values.size else 0.0
        out["contributors_max_abs_J"][name] = float(np.max(np.abs(values))) if values.size else 0.0
    return out
