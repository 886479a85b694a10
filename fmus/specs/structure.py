"""``fsi_structure``: the HHT-α structure of :mod:`structure` (paper §4, eq. 28)."""

from __future__ import annotations

from ..interface import FmuSpec, Variable
from .common import ALPHA_MIN, PYTHON_FMU_CAPABILITIES

_STRUCTURE_MODEL = ("mass", "damping", "stiffness", "stiffness_cubic")

STRUCTURE = FmuSpec(
    name="fsi_structure",
    description=(
        "Single-degree-of-freedom structure m q'' + c q' + k q + k3 q^3 = F (paper eq. 28) "
        "integrated by HHT-alpha; the force is linear in time over a communication step "
        "(force_interpolation='linear') or held (='hold')."
    ),
    variables=(
        Variable(
            "force",
            "input",
            "continuous",
            start=0.0,
            unit="N",
            description="Generalised force Q on the structure at the end of the coming step",
        ),
        Variable(
            "displacement",
            "output",
            "continuous",
            unit="m",
            description="Generalised coordinate q",
            initial_dependencies=("x0",),
        ),
        Variable("velocity", "output", "continuous", unit="m/s", description="dq/dt", initial_dependencies=("v0",)),
        Variable(
            "acceleration",
            "output",
            "continuous",
            unit="m/s2",
            description="d2q/dt2 (at t0 from equilibrium with the initial force)",
            initial_dependencies=("force",) + _STRUCTURE_MODEL + ("x0", "v0"),
        ),
        Variable(
            "kinetic_energy",
            "output",
            "continuous",
            unit="J",
            description="m v^2 / 2",
            initial_dependencies=("mass", "v0"),
        ),
        Variable(
            "strain_energy",
            "output",
            "continuous",
            unit="J",
            description="k q^2 / 2 + k3 q^4 / 4",
            initial_dependencies=("stiffness", "stiffness_cubic", "x0"),
        ),
        Variable(
            "damping_work",
            "output",
            "continuous",
            unit="J",
            description="Energy dissipated by the damper since the start time",
        ),
        Variable(
            "mass", "parameter", "fixed", start=0.5, unit="kg", minimum=0.0, exclusive_minimum=True, description="m"
        ),
        Variable("damping", "parameter", "fixed", start=0.01, unit="kg/s", minimum=0.0, description="c"),
        Variable("stiffness", "parameter", "fixed", start=1.0e5, unit="N/m", minimum=0.0, description="k"),
        Variable(
            "stiffness_cubic",
            "parameter",
            "fixed",
            start=0.0,
            unit="N/m3",
            description="k3 of the spring force k q + k3 q^3 (> 0 hardens, < 0 softens)",
        ),
        Variable(
            "alpha",
            "parameter",
            "fixed",
            start=-0.05,
            unit="1",
            minimum=ALPHA_MIN,
            maximum=0.0,
            description="HHT-alpha parameter",
        ),
        Variable("x0", "parameter", "fixed", start=0.0, unit="m", description="q at the start time"),
        Variable("v0", "parameter", "fixed", start=0.0, unit="m/s", description="dq/dt at the start time"),
        Variable(
            "max_step",
            "parameter",
            "fixed",
            start=1.0e-5,
            unit="s",
            minimum=0.0,
            exclusive_minimum=True,
            description="Largest internal HHT step; a communication step is cut into equal sub-steps",
        ),
        Variable(
            "newton_tol",
            "parameter",
            "fixed",
            start=1.0e-10,
            unit="1",
            minimum=0.0,
            exclusive_minimum=True,
            description="Relative Newton tolerance (nonlinear spring)",
        ),
        Variable(
            "newton_max_iter",
            "parameter",
            "fixed",
            type="Integer",
            start=25,
            minimum=1,
            description="Newton iteration limit per HHT step",
        ),
        Variable(
            "force_interpolation",
            "parameter",
            "fixed",
            type="String",
            start="linear",
            choices=("linear", "hold"),
            description=(
                "'linear': the load goes linearly from the force of the previous "
                "communication point to the force set before this doStep; 'hold': "
                "the force set before doStep acts over the whole step"
            ),
        ),
    ),
    capabilities=PYTHON_FMU_CAPABILITIES,
)
