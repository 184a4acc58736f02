"""Correlations between order and stress within constant-μ stages (MODEL.md §9).

Per stage of constant drag μ, four Pearson correlations:
  Q & ⟨σ_zz⟩,  Q & ⟨σ_xx⟩,  Q & |d⟨σ_xx⟩/dt|,  |dQ/dt| & |d⟨σ_xx⟩/dt|.
Derivatives are central differences inside the stage, so no derivative straddles a change of μ.

The p-values assume independent samples. Samples Δt_s apart are strongly correlated, so the
p-value for n samples is far too small; pass ``n_effective`` (e.g. n · Δt_s / (2 τ_int), or
the ratio (σ/√n)² / stderr² from ``timeseries.block_average``) for an honest one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

import numpy as np
from scipy import stats

from .timeseries import drop_transient

# Two μ values closer than this are the same stage: μ is set from a decimal schedule and
# travels through the engine as a double, so stage values differ by ≥ 0.01 while round-off is
# ~1e-16.
kMuTolerance = 1e-9


@dataclass(frozen=True)
class Correlation:
    """Pearson r with its two-sided p-value for H0: r = 0, from n pairs (n_effective if given)."""

    r: float
    p_value: float
    n: int
    n_effective: float


@dataclass(frozen=True)
class Stage:
    """A maximal run of samples with constant μ: indices [start, stop) of the series."""

    mu: float
    start: int
    stop: int


@dataclass(frozen=True)
class StageCorrelations:
    """The four correlations of MODEL.md §9 within one stage (after the settle time)."""

    stage: Stage
    t_start: float
    t_end: float
    q_sigma_zz: Correlation
    q_sigma_xx: Correlation
    q_abs_dsigma_xx: Correlation
    abs_dq_abs_dsigma_xx: Correlation


def pearson(x, y, n_effective: Optional[float] = None) -> Correlation:
    """Pearson correlation coefficient r and its p-value.

    p is the two-sided probability of |r| at least this large for independent normal pairs,
    from t = r √((m − 2)/(1 − r²)) with m − 2 degrees of freedom, m = n_effective or n.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"pearson: x and y differ in length ({x.size} and {y.size})")
    n = x.size
    if n < 3:
        raise ValueError(f"pearson: need at least 3 pairs (got {n})")
    m = float(n if n_effective is None else n_effective)
    if not 2 < m <= n:
        raise ValueError(f"pearson: n_effective must lie in (2, {n}] (got {n_effective})")
    dx, dy = x - x.mean(), y - y.mean()
    sxx, syy = float(np.dot(dx, dx)), float(np.dot(dy, dy))
    if sxx == 0 or syy == 0:
        return Correlation(float("nan"), float("nan"), n, m)
    r = float(np.clip(np.dot(dx, dy) / np.sqrt(sxx * syy), -1.0, 1.0))
    if abs(r) == 1.0:
        return Correlation(r, 0.0, n, m)
    t = r * np.sqrt((m - 2.0) / (1.0 - r * r))
    p = float(2.0 * stats.t.sf(abs(t), df=m - 2.0))
    return Correlation(r, p, n, m)


def constant_stages(mu, tolerance: float = kMuTolerance) -> List[Stage]:
    """Split a μ(t) series into maximal runs of constant μ (|Δμ| ≤ tolerance within a run)."""
    mu = np.asarray(mu, dtype=float).ravel()
    if mu.size == 0:
        return []
    breaks = np.flatnonzero(np.abs(np.diff(mu)) > tolerance) + 1
    bounds = np.concatenate(([0], breaks, [mu.size]))
    return [Stage(float(mu[a]), int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]


def central_derivative(t, y) -> np.ndarray:
    """dy/dt at the interior samples t[1:-1]: (y[i+1] − y[i−1]) / (t[i+1] − t[i−1])."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1 or t.size < 3:
        raise ValueError(
            f"central_derivative: need 1-D t and y of equal length >= 3 (got {t.shape}, {y.shape})"
        )
    return (y[2:] - y[:-2]) / (t[2:] - t[:-2])


def stage_correlations(
    t,
    mu,
    q,
    sigma_xx,
    sigma_zz,
    settle_time: float = 0.0,
    min_samples: int = 10,
) -> List[StageCorrelations]:
    """The four correlations of MODEL.md §9 in every constant-μ stage.

    t, mu, q, sigma_xx, sigma_zz: equal-length 1-D series (global ⟨σ⟩, either normalization).
    settle_time: time dropped at the start of each stage (relaxation after the μ step).
    Stages with fewer than ``min_samples`` samples after settling are skipped. The plain
    correlations use the stage's samples; those with a derivative use the interior samples,
    where the central difference is defined.
    """
    arrays = [np.asarray(a, dtype=float) for a in (t, mu, q, sigma_xx, sigma_zz)]
    t, mu, q, sxx, szz = arrays
    if any(a.shape != t.shape or a.ndim != 1 for a in arrays):
        raise ValueError(
            "stage_correlations: t, mu, q, sigma_xx, sigma_zz must be 1-D of equal length "
            f"(got {[a.shape for a in arrays]})"
        )
    results = []
    for stage in constant_stages(mu):
        s = slice(stage.start, stage.stop)
        ts, qs, xs, zs = drop_transient(t[s], q[s], sxx[s], szz[s], t0=t[stage.start] + settle_time)
        if ts.size < max(min_samples, 5):
            continue
        dq = np.abs(central_derivative(ts, qs))
        dxx = np.abs(central_derivative(ts, xs))
        inner = slice(1, -1)
        results.append(
            StageCorrelations(
                stage=stage,
                t_start=float(ts[0]),
                t_end=float(ts[-1]),
                q_sigma_zz=pearson(qs, zs),
                q_sigma_xx=pearson(qs, xs),
                q_abs_dsigma_xx=pearson(qs[inner], dxx),
                abs_dq_abs_dsigma_xx=pearson(dq, dxx),
            )
        )
    return results
