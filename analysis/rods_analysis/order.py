"""Statistics of the nematic order Q(t) (MODEL.md §8 "Nematic order", §9).

- ``q_pdf``: the PDF of Q(t) on [0, 1].
- ``q_star``: Q*, the secondary local maximum of that PDF below Q = 1 (the disordered state of
  the channel; the primary maximum is the ordered state).
- ``laminar_intervals`` / ``laminar_periods``: the maximal intervals with Q(t) > Q* and their
  durations τ_Q, whose PDF (``log_binned_pdf``) and power-law fit (``powerlaw``) are studied.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from scipy.ndimage import gaussian_filter1d

from .binning import BinnedPdf, linear_binned_pdf, log_binned_pdf

__all__ = [
    "BinnedPdf",
    "laminar_intervals",
    "laminar_periods",
    "log_binned_pdf",  # from binning: the PDF of τ_Q is shown on log bins
    "q_pdf",
    "q_star",
]

# Q* rule defaults. 100 bins of width 0.01 resolve peaks a few hundredths wide; a Gaussian of
# σ = 0.02 removes the bin-to-bin noise of a ~10⁵-sample histogram while moving a peak of width
# ≳ 0.05 by less than a bin. A secondary maximum must rise at least 5 % of the primary height
# above the valley that separates it from the primary, otherwise it is noise on a shoulder.
kQBins = 100
kQSmoothing = 0.02
kQMinProminence = 0.05


def q_pdf(q, bins: int = kQBins) -> BinnedPdf:
    """Histogram density of Q(t) on [0, 1] with ``bins`` equal bins (integrates to 1)."""
    return linear_binned_pdf(q, bins, 0.0, 1.0)


def q_star(
    q,
    bins: int = kQBins,
    smoothing: float = kQSmoothing,
    min_prominence: float = kQMinProminence,
) -> Optional[float]:
    """Q*: the position of the secondary local maximum of the smoothed PDF of Q, below 1.

    Rule (our choice; pass Q* explicitly to the laminar functions to use another):
      1. Histogram Q on [0, 1] in ``bins`` bins; smooth the density with a Gaussian of standard
         deviation ``smoothing`` (in units of Q), reflecting at 0 and 1.
      2. Local maxima are bins higher than both neighbours (an end bin: than its one neighbour).
      3. The primary maximum is the highest one. A candidate for Q* is any other local maximum
         that is not the last bin (Q* lies below 1) and whose prominence — its height above the
         lowest point between it and the primary — is at least ``min_prominence`` × the primary
         height.
      4. Q* is the centre of the highest candidate; None when there is no candidate (unimodal
         PDF), in which case the caller must supply Q*.
    The rule ranks maxima by height only. In the expected case the primary is the ordered
    state near 1 and Q* lies below it; if the disordered peak is the taller one, Q* comes out
    above the primary, and the caller should decide which level defines a laminar period.
    """
    if smoothing < 0:
        raise ValueError(f"q_star: smoothing must be >= 0 (got {smoothing})")
    pdf = q_pdf(q, bins)
    density = pdf.density.astype(float)
    if smoothing > 0:
        density = gaussian_filter1d(density, sigma=smoothing * bins, mode="reflect")
    padded = np.concatenate(([-np.inf], density, [-np.inf]))
    is_max = (padded[1:-1] > padded[:-2]) & (padded[1:-1] > padded[2:]) & (density > 0)
    maxima = np.flatnonzero(is_max)
    if maxima.size < 2:
        return None
    primary = maxima[np.argmax(density[maxima])]
    best = None
    for i in maxima:
        if i == primary or i == bins - 1:
            continue
        lo, hi = min(i, primary), max(i, primary)
        valley = density[lo : hi + 1].min()
        if (density[i] - valley) < min_prominence * density[primary]:
            continue
        if best is None or density[i] > density[best]:
            best = i
    return None if best is None else float(pdf.centres[best])


def laminar_intervals(t, q, q_star_value: float):
    """Maximal intervals with Q(t) > Q*, excluding those touching the ends of the window.

    An interval's start and end are the up- and down-crossing times of the level Q*, found by
    linear interpolation between the samples on either side (so τ_Q is not quantized to Δt_s
    and does not depend on where the sampling grid falls). Runs of samples above Q* that
    include the first or the last sample are dropped: their true length is unknown.

    Returns ``(starts, ends)``, arrays of equal length in the units of t.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1 or t.shape != q.shape:
        raise ValueError(
            f"laminar_intervals: t and q must be 1-D of equal length (got {t.shape}, {q.shape})"
        )
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("laminar_intervals: t must be strictly increasing")
    above = q > q_star_value
    if t.size < 3:
        return np.empty(0), np.empty(0)
    change = np.diff(above.astype(np.int8))
    first = np.flatnonzero(change == 1) + 1  # first sample above Q* of a run
    last = np.flatnonzero(change == -1)  # last sample above Q* of a run
    # A run that starts at sample 0 has no up-crossing; one that reaches the end has no
    # down-crossing. Pair each up-crossing with the next down-crossing.
    if last.size and (first.size == 0 or last[0] < first[0]):
        last = last[1:]
    first = first[: last.size]
    if first.size == 0:
        return np.empty(0), np.empty(0)

    def crossing(i_below, i_above):
        frac = (q_star_value - q[i_below]) / (q[i_above] - q[i_below])
        return t[i_below] + frac * (t[i_above] - t[i_below])

    starts = crossing(first - 1, first)
    ends = crossing(last + 1, last)
    return starts, ends


def laminar_periods(t, q, q_star_value: float) -> np.ndarray:
    """Durations τ_Q of the laminar intervals (see ``laminar_intervals``)."""
    starts, ends = laminar_intervals(t, q, q_star_value)
    return ends - starts
