"""Histogram estimates of a PDF, on linear and on logarithmic bins (MODEL.md §9).

Heavy-tailed samples (laminar periods τ_Q, local pressures) span decades, so their PDFs are
shown on bins of equal width in log x: each decade is cut into ``bins_per_decade`` bins whose
edges are the powers 10^(k / bins_per_decade), so that bins from different samples line up.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class BinnedPdf(NamedTuple):
    """A histogram PDF. ``density[i] = counts[i] / (n · width_i)`` integrates to 1 over the bins.

    centres: bin centres (arithmetic for linear bins, geometric for log bins).
    density: estimated PDF in each bin, in 1/(unit of x).
    counts:  number of samples in each bin (Poisson error of density: density/√counts).
    """

    centres: np.ndarray
    density: np.ndarray
    counts: np.ndarray


def linear_binned_pdf(x, bins: int, lo: float, hi: float) -> BinnedPdf:
    """PDF of x on ``bins`` equal bins spanning [lo, hi]; values outside are rejected."""
    x = np.asarray(x, dtype=float).ravel()
    if bins < 1:
        raise ValueError(f"linear_binned_pdf: bins must be >= 1 (got {bins})")
    if not hi > lo:
        raise ValueError(f"linear_binned_pdf: need hi > lo (got lo={lo}, hi={hi})")
    outside = np.count_nonzero((x < lo) | (x > hi) | ~np.isfinite(x))
    if outside:
        raise ValueError(
            f"linear_binned_pdf: {outside} of {x.size} values lie outside [{lo}, {hi}] or are "
            "not finite"
        )
    if x.size == 0:
        raise ValueError("linear_binned_pdf: empty sample")
    edges = np.linspace(lo, hi, bins + 1)
    counts, _ = np.histogram(x, bins=edges)
    density = counts / (x.size * np.diff(edges))
    return BinnedPdf(0.5 * (edges[:-1] + edges[1:]), density, counts)


def log_bin_edges(x_min: float, x_max: float, bins_per_decade: int) -> np.ndarray:
    """Edges 10^(k / bins_per_decade) covering [x_min, x_max] (both > 0), at least one bin."""
    if bins_per_decade < 1:
        raise ValueError(f"log_bin_edges: bins_per_decade must be >= 1 (got {bins_per_decade})")
    k_lo = int(np.floor(np.log10(x_min) * bins_per_decade))
    k_hi = int(np.ceil(np.log10(x_max) * bins_per_decade))
    # Round-off in log10 can put x_min just below 10^(k_lo/b) or x_max just above 10^(k_hi/b).
    while 10.0 ** (k_lo / bins_per_decade) > x_min:
        k_lo -= 1
    while 10.0 ** (k_hi / bins_per_decade) < x_max:
        k_hi += 1
    k_hi = max(k_hi, k_lo + 1)
    return 10.0 ** (np.arange(k_lo, k_hi + 1) / bins_per_decade)


def log_binned_pdf(x, bins_per_decade: int = 5) -> BinnedPdf:
    """PDF of a positive sample on logarithmic bins (``bins_per_decade`` per factor 10).

    Bins run from the decade edge below min(x) to the one above max(x); empty bins are kept
    (density 0) so that the caller sees the gaps. Centres are geometric means of the edges.
    Non-positive values are rejected: filter them first (``pressure`` reports the tensile
    fraction apart).
    """
    x = np.asarray(x, dtype=float).ravel()
    if x.size == 0:
        raise ValueError("log_binned_pdf: empty sample")
    bad = np.count_nonzero(~(x > 0) | ~np.isfinite(x))
    if bad:
        raise ValueError(
            f"log_binned_pdf: {bad} of {x.size} values are not finite and positive; "
            "keep only x > 0 before log binning"
        )
    edges = log_bin_edges(float(x.min()), float(x.max()), bins_per_decade)
    counts, _ = np.histogram(x, bins=edges)
    density = counts / (x.size * np.diff(edges))
    return BinnedPdf(np.sqrt(edges[:-1] * edges[1:]), density, counts)
