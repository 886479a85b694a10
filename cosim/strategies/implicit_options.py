"""The scenario options of the implicit strategy: acceleration, tolerances per quantity, policy.

They are schema nodes (:mod:`cosim.spec`), so a scenario's ``coupling`` section is
validated against them before anything runs, with one line per problem naming the key, the value
and what is allowed. The acceleration's own options come from the class registered under its name
in :data:`cosim.acceleration.ACCELERATIONS` (each declares them as data): a new accelerator needs
no edit here.

.. code-block:: yaml

    coupling:
      strategy: implicit
      step: 1.0e-5
      predictor: second_order          # first guess of the wall motion at t_{n+1}
      acceleration: {name: iqn-ils, reuse: 2, initial_relaxation: 0.1}
      rtol: 1.0e-8                     # every quantity, unless tolerances.<quantity>.rtol is given
      tolerances:
        displacement: {atol: 1.0e-12}  # m
        velocity: {atol: 1.0e-9}       # m/s
        force: {atol: 1.0e-9, rtol: 1.0e-7}   # N
      max_iterations: 50
      on_max_iterations: error         # or accept (the step is kept and flagged)
"""

from __future__ import annotations

from ..acceleration import ACCELERATIONS
from ..spec import Scalar, Section

#: the interface quantities whose residuals decide convergence, with their units and the
#: default absolute tolerance (round-off level for the seed case: q ~ 0.1 m, v ~ 10 m/s, F ~ 1e3 N)
QUANTITIES = {
    "displacement": ("m", 1e-12),
    "velocity": ("m/s", 1e-9),
    "force": ("N", 1e-9),
}
DEFAULT_ACCELERATION = "iqn-ils"


ACCELERATION = Section(
    {
        "name": Scalar(
            str,
            DEFAULT_ACCELERATION,
            "interface accelerator (registry cosim.acceleration.ACCELERATIONS): "
            + "; ".join(f"{k}: {c.summary}" for k, c in ACCELERATIONS.items()),
            choices=tuple(ACCELERATIONS),
        )
    },
    default={},
    doc="how each next force guess is made from the iterates of the step; the other keys are the "
    "options of the accelerator it names",
    chooser="name",
    variants={name: dict(cls.options) for name, cls in ACCELERATIONS.items()},
)


def _tolerance(quantity: str, unit: str, atol: float) -> Section:
    return Section(
        {
            "atol": Scalar(float, atol, f"absolute tolerance on the {quantity} residual", low=0.0, unit=unit),
            "rtol": Scalar(
                float,
                None,
                f"relative tolerance on the {quantity} residual (null: coupling.rtol)",
                low=0.0,
                nullable=True,
            ),
        },
        default={},
        doc=f"convergence of the {quantity}: |r| <= atol + rtol |{quantity}|",
    )


TOLERANCES = Section(
    {name: _tolerance(name, unit, atol) for name, (unit, atol) in QUANTITIES.items()},
    default={},
    doc="per-quantity tolerances; the step has converged when every one is met",
)

OPTIONS = {
    "acceleration": ACCELERATION,
    "max_iterations": Scalar(
        int,
        50,
        "evaluations of the structure and the fluid per step (after the prediction) before on_max_iterations applies",
        low=1,
    ),
    "rtol": Scalar(float, 1e-8, "relative tolerance of every quantity not given its own tolerances.<q>.rtol", low=0.0),
    "tolerances": TOLERANCES,
    "on_max_iterations": Scalar(
        str,
        "error",
        "error: stop the run naming the step, the time and the residuals; "
        "accept: keep the last iterate and flag the step "
        "(/strategy/converged = 0, the summary's flagged steps)",
        choices=("error", "accept"),
    ),
}


def resolved_tolerances(rtol: float, tolerances: dict) -> dict:
    """``{quantity: {"atol", "rtol"}}`` with the defaults filled (``coupling.rtol`` where null)."""
    out = {}
    for name, (_, atol) in QUANTITIES.items():
        given = tolerances.get(name) or {}
        own_rtol = given.get("rtol")
        out[name] = {"atol": given.get("atol", atol), "rtol": rtol if own_rtol is None else own_rtol}
    return out
