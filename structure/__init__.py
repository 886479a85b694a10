"""HHT-α structural dynamics for eq. (28) of the seed paper, m·q̈ + f(q, q̇) = Q.

Pure numerics (numpy/scipy): no FMI, no files. Typical use::

    from structure import piston_model, HHTStepper
    model = piston_model(mass=0.5, damping=0.01, stiffness=1e5)
    stepper = HHTStepper(model, alpha=-0.05)
    s0 = stepper.initial_state(t0=0.0, q0=0.0, v0=0.0, load0=0.0)
    s1 = stepper.advance(s0, t_end=1e-5, load_start=0.0, load_end=-100.0, max_step=1e-5)

States are immutable values: rollback is keeping the old one.
"""

from .analysis import SpectralProperties, amplification_matrix, spectral_properties
from .energy import kinetic_energy, mechanical_energy, numerical_dissipation, strain_energy
from .errors import NewtonConvergenceError, StructureInputError
from .hht import HHTStepper, NewtonReport, hht_coefficients
from .models import (
    MODELS,
    CallableModel,
    CubicSpringModel,
    LinearModel,
    StructuralModel,
    build_model,
    model_parameters,
    piston_model,
    tangent_error,
)
from .state import StructureState

__all__ = [
    "CallableModel",
    "CubicSpringModel",
    "HHTStepper",
    "LinearModel",
    "MODELS",
    "NewtonConvergenceError",
    "NewtonReport",
    "SpectralProperties",
    "StructuralModel",
    "StructureInputError",
    "StructureState",
    "amplification_matrix",
    "build_model",
    "hht_coefficients",
    "kinetic_energy",
    "mechanical_energy",
    "model_parameters",
    "numerical_dissipation",
    "piston_model",
    "spectral_properties",
    "strain_energy",
    "tangent_error",
]
