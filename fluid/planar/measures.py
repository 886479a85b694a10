"""Error measures of radially symmetric planar solutions against their exact profiles, shared by
the tests and the benchmarks, so that this solver and a peer's particle output are measured
alike (by particle positions and densities only)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..arrays import FloatArray
from ..noh import NohSolution
from ..sedov import SedovSolution
from ..verification import front_position, l1_error


def radial_profile(
    r: npt.ArrayLike, values: npt.ArrayLike, width: float, r_max: float
) -> tuple[FloatArray, FloatArray]:
    """``(centres, medians)`` of ``values`` in radial bins of ``width`` on [0, r_max] (bins
    without particles are left out): a profile robust to the scatter of single particles."""
    radii, samples = np.asarray(r, dtype=float), np.asarray(values, dtype=float)
    edges = np.arange(0.0, r_max + width, width)
    index = np.digitize(radii, edges) - 1
    centres: list[float] = []
    medians: list[float] = []
    for k in range(edges.size - 1):
        inside = index == k
        if inside.any():
            centres.append(0.5 * (edges[k] + edges[k + 1]))
            medians.append(float(np.median(samples[inside])))
    return np.array(centres), np.array(medians)


def noh_errors(
    x: FloatArray, y: FloatArray, rho: FloatArray, t: float, solution: NohSolution, spacing: float
) -> dict[str, float]:
    """Noh's implosion at time ``t``: the post-shock density (median over the particles with
    r in [R_s/4, 3 R_s/4], clear of the wall-heated centre and of the smeared shock) against
    the exact ``solution.post_shock_density``; the wall-heating dip (median over r < R_s/8);
    the shock radius (where the binned radial profile, bins of one spacing, crosses the
    mid-level between the exact post- and pre-shock densities, scanning inwards); L1(rho) over
    the particles within 2 R_s."""
    r = np.hypot(x, y)
    shock = solution.shock_radius(t)
    post = solution.post_shock_density
    plateau = float(np.median(rho[(r >= 0.25 * shock) & (r <= 0.75 * shock)]))
    centre = float(np.median(rho[r < 0.125 * shock]))
    centres, profile = radial_profile(r, rho, spacing, 2.0 * shock)
    ahead = float(solution.sample(np.array([shock]), t).rho[0])
    outer = centres > 0.25 * shock
    radius = front_position(centres[outer], profile[outer], 0.5 * (post + ahead), "right_to_left")
    near = r < 2.0 * shock
    return {
        "post_shock_density": plateau,
        "post_shock_error": plateau / post - 1.0,
        "centre_density": centre,
        "wall_heating_error": centre / post - 1.0,
        "shock_radius": radius,
        "shock_radius_error": radius / shock - 1.0,
        "l1_rho": l1_error(rho[near], solution.sample(r[near], t).rho),
    }


def sedov_errors(
    x: FloatArray, y: FloatArray, rho: FloatArray, t: float, solution: SedovSolution, spacing: float
) -> dict[str, float]:
    """Sedov's blast at time ``t``: the peak of the binned radial density profile (bins of one
    spacing) against the exact post-shock density; the shock radius (where that profile
    crosses the mid-level between its peak and the ambient density, scanning inwards); L1(rho)
    over the particles within 1.25 R_s; the particles shot ahead of the shock (rho > 1.5 rho0
    beyond 1.07 R_s, where the exact gas is at rest and ambient)."""
    r = np.hypot(x, y)
    shock = solution.shock_radius(t)
    centres, profile = radial_profile(r, rho, spacing, 1.5 * shock)
    peak = float(profile.max())
    exact_peak = float(solution.post_shock(t).rho)
    radius = front_position(centres, profile, 0.5 * (peak + solution.rho0), "right_to_left")
    near = r < 1.25 * shock
    return {
        "peak_density": peak,
        "peak_density_error": peak / exact_peak - 1.0,
        "shock_radius": radius,
        "shock_radius_error": radius / shock - 1.0,
        "l1_rho": l1_error(rho[near], solution.sample(r[near], t).rho),
        "particles_ahead": float(np.sum((r > 1.07 * shock) & (rho > 1.5 * solution.rho0))),
    }
