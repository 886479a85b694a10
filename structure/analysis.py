"""Spectral analysis of HHT-α on the undamped oscillator q̈ + ω² q = 0.

Closed-form amplification matrix of Hilber, Hughes & Taylor (1977), in the form of Hughes
(1987, §9.3): X_{n+1} = A X_n with X = (q, Δt q̇, Δt² q̈) and Ω = ωΔt,

    A = 1/D [[1 + αβΩ²,   1,                     1/2 − β                     ],
             [−γΩ²,       1 − (1+α)(γ − β)Ω²,    1 − γ − (1+α)(γ/2 − β)Ω²    ],
             [−Ω²,        −(1+α)Ω²,              −(1+α)(1/2 − β)Ω²          ]],
    D = 1 + (1+α)βΩ².

Its principal eigenvalues λ = exp(Ω̄(−ξ̄ ± i)) give the discrete frequency ω̄ = arg(λ)/Δt, the
period T̄ = 2π/ω̄ and the amplitude ratio per discrete cycle |λ|^(2π/arg λ).
"""

import math
from typing import NamedTuple

import numpy as np

from .arrays import FloatArray
from .hht import hht_coefficients
from .validation import non_negative_scalar


class SpectralProperties(NamedTuple):
    """HHT-α accuracy at one Ω = ωΔt.

    spectral_radius
        max |λ| over the three eigenvalues.
    period_elongation
        T̄/T − 1 (NaN when the principal roots are real: no oscillation is resolved).
    damping_ratio
        Algorithmic damping ratio ξ̄ = −ln|λ| / arg λ.
    amplitude_decay_per_cycle
        1 − |λ|^(2π / arg λ): the fraction of amplitude lost over one discrete period T̄.
    """

    spectral_radius: float
    period_elongation: float
    damping_ratio: float
    amplitude_decay_per_cycle: float


def amplification_matrix(alpha: float, omega_dt: float) -> FloatArray:
    """HHT-α amplification matrix for X = (q, Δt q̇, Δt² q̈), undamped oscillator, Ω = ω·Δt."""
    alpha, beta, gamma = hht_coefficients(alpha)
    omega2 = non_negative_scalar("omega_dt", omega_dt) ** 2
    denominator = 1.0 + (1.0 + alpha) * beta * omega2
    return (
        np.array(
            [
                [1.0 + alpha * beta * omega2, 1.0, 0.5 - beta],
                [
                    -gamma * omega2,
                    1.0 - (1.0 + alpha) * (gamma - beta) * omega2,
                    1.0 - gamma - (1.0 + alpha) * (0.5 * gamma - beta) * omega2,
                ],
                [-omega2, -(1.0 + alpha) * omega2, -(1.0 + alpha) * (0.5 - beta) * omega2],
            ]
        )
        / denominator
    )


def spectral_properties(alpha: float, omega_dt: float) -> SpectralProperties:
    """Spectral radius, period elongation, algorithmic damping and amplitude decay at Ω = ω·Δt."""
    eigenvalues = np.linalg.eigvals(amplification_matrix(alpha, omega_dt))
    radius = float(np.max(np.abs(eigenvalues)))
    complex_roots = eigenvalues[eigenvalues.imag > 0.0]
    if complex_roots.size == 0:
        return SpectralProperties(radius, math.nan, math.nan, math.nan)
    principal = complex_roots[np.argmax(np.abs(complex_roots))]
    phase, modulus = float(np.angle(principal)), float(np.abs(principal))
    return SpectralProperties(
        spectral_radius=radius,
        period_elongation=omega_dt / phase - 1.0,
        damping_ratio=-math.log(modulus) / phase,
        amplitude_decay_per_cycle=1.0 - modulus ** (2.0 * math.pi / phase),
    )
