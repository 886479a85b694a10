"""Forms of the energy equation (registry :data:`ENERGY_EQUATIONS`).

Both forms pair with the momentum equation (21) and conserve the total energy of the particles
exactly (up to time integration): summed over a pair (i, j), what they give the two particles'
internal energies is m_i m_j (p_i/rho_i^2 + p_j/rho_j^2 + Theta_ij) v_ij dW_ij/dx_i, the
kinetic energy the pair's force (21) takes.  They differ in how that work is shared:

- ``"eq22"``: the paper's (22), de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Theta_ij)
  v_ij dW_ij/dx_i: each particle gets half of the pair's work.  At a contact where p_j/rho_j^2 is
  far above p_i/rho_i^2 the cold particle i pays half the hot one's expansion work: measured on a
  pressure ratio of 1e4 (Toro's test 3 type, 300 particles), the last cold particle (e = 250 J/kg
  next to 2.5e6 J/kg) reaches e < 0 in the 4th CFL step.
- ``"compatible"`` (the default): de_i/dt = p_i/rho_i^2 sum_j m_j v_ij dW_ij/dx_i
  + 1/2 sum_j m_j Theta_ij v_ij dW_ij/dx_i.  Each particle does its own p dV work: with the
  summation density (10), sum_j m_j v_ij dW_ij/dx_i is d rho_i/dt, so de_i = (p_i/rho_i^2) d rho_i,
  the first law for a reversible change (Monaghan 2005, "Smoothed particle hydrodynamics", §2.6,
  derives this form from the particles' Lagrangian).  An expanding particle loses e in
  proportion to its own e, so it cannot be driven below zero by a neighbour.  The viscous part
  stays symmetric in both forms (it only heats).

The default is chosen by measurement (``benchmarks/fluid/robustness.py --part energy``, both with
the conservative energy step): on the 1e4 contact "eq22" stops in its first step (particle 149
at e < 0) and "compatible" runs through with every e > 0 and the particles in order; on Sod
"compatible" is the more accurate at every N measured (L1(rho) 1.883e-3 against 1.906e-3 at 400
particles, 5.12e-4 against 5.19e-4 at 1600); on the paper's Fig. 7 it has the smaller L1(rho) at
500 particles (1.607e-2 against 1.639e-2) and the larger at 4000 (4.33e-3 against 4.28e-3), and
L1(p) 1 % (500) to 3 % (4000) larger.  The paper's (22) stays selectable.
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
