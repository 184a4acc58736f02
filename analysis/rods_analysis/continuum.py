"""Continuum references for the channel (MODEL.md §9, §10 check 8).

Perfectly aligned rods growing at rate a fill the channel with the expansion flow v_z = a z.
Momentum balance of the slab beyond z (inertia ρ a² z plus drag ρ μ a z per unit area, ρ the
areal mass density) integrated from the open end z = L, where the stress vanishes, gives the
Love–Weber stress

    σ_zz^love(z) = ½ ρ a (a + μ) (z² − L²)        (with inertia)
    σ_zz^love(z) = ½ ρ μ a (z² − L²)              (overdamped limit, a ≪ μ)

with ρ = Σ m / (L_x L_z). The engine's "paper" normalization is half the Love stress
(MODEL.md §8): multiply by ``kPaperPerLove``.

If the pressure P(z) = P0 (1 − z²/L²) is sampled at z uniform on [−L, L], then
P ≤ p ⇔ |z|/L ≥ √(1 − p/P0), so the CDF is 1 − √(1 − p/P0) and the PDF
F0(P) = 1 / (2 P0 √(1 − P/P0)) on [0, P0] — the reference for the local pressure PDFs.
"""

from __future__ import annotations

import numpy as np

kPaperPerLove = 0.5  # σ_paper = σ_love / 2 (MODEL.md §8)


def mass_density(masses, lx: float, lz: float) -> float:
    """Areal mass density ρ = Σ m / (L_x L_z), in mass per unit area."""
    if not (lx > 0 and lz > 0):
        raise ValueError(f"mass_density: L_x and L_z must be positive (got {lx}, {lz})")
    return float(np.sum(masses)) / (lx * lz)


def _check_rates(a: float, mu: float, half_length: float) -> None:
    if not half_length > 0:
        raise ValueError(f"continuum: the half length L must be positive (got {half_length})")
    if a < 0 or mu < 0:
        raise ValueError(f"continuum: growth rate a and drag μ must be >= 0 (got {a}, {mu})")


def love_stress_zz(z, rho: float, a: float, mu: float, half_length: float):
    """σ_zz^love(z) = ½ ρ a (a + μ)(z² − L²), aligned rods with inertia and drag."""
    _check_rates(a, mu, half_length)
    z = np.asarray(z, dtype=float)
    return 0.5 * rho * a * (a + mu) * (z**2 - half_length**2)


def love_stress_zz_overdamped(z, rho: float, a: float, mu: float, half_length: float):
    """σ_zz^love(z) = ½ ρ μ a (z² − L²), the overdamped limit (inertia neglected)."""
    _check_rates(a, mu, half_length)
    z = np.asarray(z, dtype=float)
    return 0.5 * rho * mu * a * (z**2 - half_length**2)


def central_pressure(rho: float, a: float, mu: float, half_length: float, inertia: bool = True):
    """P0 = −σ_zz^love(0): ½ ρ a (a + μ) L² (or ½ ρ μ a L² overdamped)."""
    f = love_stress_zz if inertia else love_stress_zz_overdamped
    return float(-f(0.0, rho, a, mu, half_length))


def uniform_z_pressure_pdf(p, p0: float):
    """F0(P) = 1 / (2 P0 √(1 − P/P0)) for 0 ≤ P < P0, zero outside (integrable at P0)."""
    if not p0 > 0:
        raise ValueError(f"uniform_z_pressure_pdf: P0 must be positive (got {p0})")
    p = np.asarray(p, dtype=float)
    inside = (p >= 0) & (p < p0)
    out = np.zeros_like(p)
    out[inside] = 1.0 / (2.0 * p0 * np.sqrt(1.0 - p[inside] / p0))
    return out


def uniform_z_pressure_cdf(p, p0: float):
    """CDF of F0: 1 − √(1 − P/P0) on [0, P0]; 0 below, 1 above."""
    if not p0 > 0:
        raise ValueError(f"uniform_z_pressure_cdf: P0 must be positive (got {p0})")
    p = np.clip(np.asarray(p, dtype=float), 0.0, p0)
    return 1.0 - np.sqrt(1.0 - p / p0)
