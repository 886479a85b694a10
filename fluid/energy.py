"""Forms of the energy equation (registry :data:`ENERGY_EQUATIONS`).

Both forms pair with the momentum equation (21) and conserve the total energy of the particles
exactly (up to time integration): summed over a pair (i, j), what they give the two particles'
internal energies is m_i m_j (p_i/rho_i^2 + p_j/rho_j^2 + Theta_ij) v_ij dW_ij/dx_i, the
kinetic energy the pair's force (21) takes.  They differ in how that work is shared:

- ``"eq22"``: the paper's (22), de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Theta_ij)
  v_ij dW_ij/dx_i: each particle gets half of the pair's work.  At a contact where p_j/rho_j^2 is
  far above p_i/rho_i^2 the cold particle i pays half the hot one's expansion work, which at a
  large pressure ratio drives its internal energy below zero within a few steps.
- ``"compatible"`` (the default): de_i/dt = p_i/rho_i^2 sum_j m_j v_ij dW_ij/dx_i
  + 1/2 sum_j m_j Theta_ij v_ij dW_ij/dx_i.  Each particle does its own p dV work: with the
  summation density (10), sum_j m_j v_ij dW_ij/dx_i is d rho_i/dt, so de_i = (p_i/rho_i^2) d rho_i,
  the first law for a reversible change (Monaghan 2005, "Smoothed particle hydrodynamics", §2.6,
  derives this form from the particles' Lagrangian).  An expanding particle loses e in
  proportion to its own e, so it cannot be driven below zero by a neighbour.  The viscous part
  stays symmetric in both forms (it only heats).

The default is chosen by measurement (``benchmarks/fluid/robustness.py --part energy``; the
figures are in docs/measurements/fluid.md): on a 1e4 pressure-ratio contact "eq22" stops with a
negative internal energy and "compatible" runs through with every e > 0, and on Sod and the
paper's Fig. 7 the two are equally accurate to within a few per cent.  The paper's (22) stays
selectable.
"""

from __future__ import annotations

from typing import Any

from .params import Param


class EnergyEquation:
    """Base of the energy-equation registry entries.

    ``OWN_SHARE`` s is the weight of the particle's own p/rho^2 in its share of a pair's pressure
    work: de_i/dt gets (s p_i/rho_i^2 + (1 - s) p_j/rho_j^2 + Theta_ij/2) m_j v_ij dW_ij/dx_i, so
    the pair's two shares always add up to the work of (21).
    """

    PARAMS: tuple[Param, ...] = ()
    OWN_SHARE = 0.5

    def __init__(self, params: dict[str, Any]) -> None:
        self.params = params


class PaperEnergyEquation(EnergyEquation):
    """The paper's eq. (22): each particle of a pair gets half of the pair's pressure work."""

    OWN_SHARE = 0.5


class CompatibleEnergyEquation(EnergyEquation):
    """de_i/dt = (p_i/rho_i^2) sum_j m_j v_ij dW_ij/dx_i + viscous heating: de = p/rho^2 d rho."""

    OWN_SHARE = 1.0


ENERGY_EQUATIONS = {"compatible": CompatibleEnergyEquation, "eq22": PaperEnergyEquation}
