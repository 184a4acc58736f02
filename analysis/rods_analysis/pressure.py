"""Local pressure statistics (MODEL.md §8 "Local field", §9).

The engine records the local virial stress on a grid of cells (default 10×10) every Δt_s. The
local pressures are P_x = −σ_xx and P_z = −σ_zz; every cell at every sample time is one value.
Compressive values (P > 0) are studied on log bins and fitted by a power law over a chosen
range. Tensile values (P < 0) occur although every contact force is repulsive: a cell holds the
rods whose centres lie in it, and one rod's term r^{ic}_α F^{ic}_α is positive when its lever arm
c − r_i runs along the rod. They and the exact zeros (cells without contacts) are counted apart,
since a log-binned PDF cannot show them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .binning import BinnedPdf, log_binned_pdf

kDefaultBinsPerDecade = 10


@dataclass(frozen=True)
class PressurePdf:
    """Log-binned PDF of the positive pressures of one component.

    pdf: density normalised over the positive values only (it integrates to 1, not to
         ``positive_fraction``); multiply by ``positive_fraction`` for the density per value.
    tensile_fraction, zero_fraction, positive_fraction: shares of P < 0, P = 0, P > 0 among all
         ``n_values`` cell-samples (they sum to 1).
    """

    pdf: BinnedPdf
    n_values: int
    positive_fraction: float
    tensile_fraction: float
    zero_fraction: float


@dataclass(frozen=True)
class BinnedPowerLaw:
    """Least-squares power law density ≈ amplitude · P^(−exponent) over [lo, hi].

    exponent_stderr: from the fit's covariance, scaled by the residual scatter.
    n_bins: number of bins used (centre in [lo, hi], nonzero count).
    """

    exponent: float
    exponent_stderr: float
    amplitude: float
    lo: float
    hi: float
    n_bins: int
    weighted: bool


def local_pressures(sigma_xx, sigma_zz):
    """P_x = −σ_xx and P_z = −σ_zz, flattened over samples and cells.

    sigma_xx, sigma_zz: arrays [n_samples, nz, nx] of the local stress (any normalization, the
    pressures keep it).
    """
    sxx = np.asarray(sigma_xx, dtype=float)
    szz = np.asarray(sigma_zz, dtype=float)
    if sxx.shape != szz.shape or sxx.ndim != 3:
        raise ValueError(
            "local_pressures: sigma_xx and sigma_zz must both be [n_samples, nz, nx] "
            f"(got {sxx.shape} and {szz.shape})"
        )
    if not (np.all(np.isfinite(sxx)) and np.all(np.isfinite(szz))):
        raise ValueError("local_pressures: the stress field contains non-finite values")
    return -sxx.ravel(), -szz.ravel()


def pressure_pdf(p, bins_per_decade: int = kDefaultBinsPerDecade) -> PressurePdf:
    """Log-binned PDF of the positive values of p, with the tensile and zero fractions apart."""
    p = np.asarray(p, dtype=float).ravel()
    n = p.size
    if n == 0:
        raise ValueError("pressure_pdf: no pressure values")
    positive = p[p > 0]
    if positive.size == 0:
        raise ValueError("pressure_pdf: no positive (compressive) values to bin")
    n_tensile = int(np.count_nonzero(p < 0))
    n_zero = n - positive.size - n_tensile
    return PressurePdf(
        pdf=log_binned_pdf(positive, bins_per_decade),
        n_values=n,
        positive_fraction=positive.size / n,
        tensile_fraction=n_tensile / n,
        zero_fraction=n_zero / n,
    )


def pressure_pdfs(sigma_xx, sigma_zz, bins_per_decade: int = kDefaultBinsPerDecade):
    """``(pdf_x, pdf_z)``: ``pressure_pdf`` of P_x and P_z of a local stress time series."""
    p_x, p_z = local_pressures(sigma_xx, sigma_zz)
    return pressure_pdf(p_x, bins_per_decade), pressure_pdf(p_z, bins_per_decade)


def fit_binned_power_law(pdf: BinnedPdf, lo: float, hi: float, weighted: bool = True):
    """Fit ln density = ln A − β ln P by least squares over the bins with centre in [lo, hi].

    Only bins with a nonzero count enter (ln 0 is undefined). With ``weighted`` each bin has
    weight ∝ its count, the inverse Poisson variance of ln density (var ln n ≈ 1/n), so that
    sparsely filled far-tail bins do not dominate; unweighted is plain OLS in log-log. The
    standard error comes from the covariance scaled by the residual scatter (χ²/dof), so it
    also covers deviations from a pure power law. This complements the CSN maximum-likelihood
    fit of ``powerlaw`` (which needs no binning and is preferred for exponent estimates); the
    binned fit is what a log-log plot shows.
    """
    if not hi > lo > 0:
        raise ValueError(f"fit_binned_power_law: need 0 < lo < hi (got lo={lo}, hi={hi})")
    c = np.asarray(pdf.centres, dtype=float)
    d = np.asarray(pdf.density, dtype=float)
    counts = np.asarray(pdf.counts, dtype=float)
    use = (c >= lo) & (c <= hi) & (counts > 0)
    n_bins = int(np.count_nonzero(use))
    if n_bins < 3:
        raise ValueError(
            f"fit_binned_power_law: {n_bins} nonempty bins in [{lo}, {hi}]; need at least 3 "
            "(widen the range or use more bins per decade)"
        )
    X = np.column_stack((np.ones(n_bins), np.log(c[use])))
    y = np.log(d[use])
    w = counts[use] if weighted else np.ones(n_bins)
    sw = np.sqrt(w)
    coef, *_ = np.linalg.lstsq(X * sw[:, None], y * sw, rcond=None)
    resid = y - X @ coef
    dof = n_bins - 2
    scale = float(np.sum(w * resid**2) / dof) if dof > 0 else np.nan
    cov = np.linalg.inv(X.T @ (X * w[:, None])) * scale
    return BinnedPowerLaw(
        exponent=float(-coef[1]),
        exponent_stderr=float(np.sqrt(cov[1, 1])),
        amplitude=float(np.exp(coef[0])),
        lo=float(lo),
        hi=float(hi),
        n_bins=n_bins,
        weighted=weighted,
    )
