"""Energies of a structural state and the discrete energy balance of HHT-α.

The works themselves are accumulated by the stepper in the state (``load_work``,
``damping_work``), sub-step by sub-step, with the trapezoidal rule
W = Δq · (F_n + F_{n+1}) / 2. For α = 0 and a linear model this closes the discrete balance
exactly: E_{n+1} − E_n = W_load − W_damping (the average-acceleration identity). For α < 0 the
difference is the energy HHT-α removes numerically, returned by ``numerical_dissipation``.
"""

from .models import StructuralModel
from .state import StructureState


def kinetic_energy(model: StructuralModel, state: StructureState) -> float:
    """½ q̇·M·q̇ [J]."""
    v = state.v
    return 0.5 * float(v @ model.mass_matrix @ v)


def strain_energy(model: StructuralModel, state: StructureState) -> float:
    """Potential of the restoring force at q, zero at q = 0 [J] (½ q·K·q, or ½k1q² + ¼k3q⁴, ...)."""
    return model.strain_energy(state.q)


def mechanical_energy(model: StructuralModel, state: StructureState) -> float:
    """Kinetic plus strain energy [J]."""
    return kinetic_energy(model, state) + strain_energy(model, state)


def numerical_dissipation(model: StructuralModel, reference: StructureState, state: StructureState) -> float:
    """Energy the time integration removed between ``reference`` and ``state`` [J].

    E(reference) + ΔW_load − ΔW_damping − E(state): zero to round-off for α = 0 on a linear
    model. For α < 0 it is HHT-α's algorithmic dissipation (positive; O((ωΔt)³) per cycle in free
    vibration) plus, with a damper, the O(ζ(ωΔt)²) difference, of either sign, between the
    trapezoidal damper work and the α-weighted damping force the scheme applies. For a nonlinear
    spring it also holds the trapezoidal-rule error of the strain energy (bounded, O(Δt²)).
    """
    load_work = state.load_work - reference.load_work
    damping_work = state.damping_work - reference.damping_work
    return mechanical_energy(model, reference) + load_work - damping_work - mechanical_energy(model, state)
