"""Power-law fits after Clauset, Shalizi & Newman, SIAM Review 51, 661 (2009) ("CSN").

Model: p(x) ∝ x^(−α) for x ≥ x_min. Used for the laminar periods τ_Q and for the local pressures
of MODEL.md §9. The recipe, with the CSN section for each step:

1. For a given x_min, α by maximum likelihood (§3.1):
   continuous  α̂ = 1 + n / Σ ln(x_i / x_min),  σ(α̂) = (α̂ − 1)/√n  (eqs. 3.1, 3.2);
   discrete    maximise L(α) = −n ln ζ(α, x_min) − α Σ ln x_i  (eq. 3.5; ζ the Hurwitz zeta),
               σ(α̂) = 1/√(−L''(α̂)) (the observed Fisher information).
2. x_min minimises the Kolmogorov–Smirnov distance D between the tail data and the fitted
   model (§3.3).
3. Goodness of fit (§4.1): the p-value is the fraction of semi-parametric bootstrap samples,
   each refitted by steps 1–2, whose D is at least the observed one. p ≤ 0.1 rules the power
   law out.
4. Alternatives (§5): Vuong's normalized log-likelihood ratio against an exponential and a
   lognormal, each fitted by maximum likelihood to the same tail x ≥ x_min (truncated there).
   R > 0 favours the power law; its p-value says whether the sign can be trusted.

All randomness comes from a numpy Generator seeded by the caller, so results are reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy import optimize, special

# Tails shorter than this are not considered as x_min candidates: with a handful of points the
# KS distance of a 1-parameter fit is small by chance and the scan would run off to the largest
# values. 50 keeps σ(α̂)/(α̂ − 1) = 1/√n_tail ≤ 14 %. Raise it (e.g. to 10 % of the sample) when
# the alternative is a steep distribution such as an exponential: a short enough stretch of any
# smooth tail passes for a power law, and the test then has no power (see the tests).
kDefaultMinTail = 50
# Search interval for a discrete α̂. ζ(α, x_min) diverges at α = 1; exponents above 20 do not
# occur for the observables of this study (typical 1.5–4).
kDiscreteAlphaRange = (1.0 + 1e-6, 20.0)


@dataclass(frozen=True)
class PowerLawFit:
    """A fitted power law p(x) ∝ x^(−alpha), x ≥ xmin.

    alpha, alpha_stderr: MLE exponent and its standard error.
    xmin:        lower bound of the power-law tail (chosen by KS or given).
    n_tail:      number of samples ≥ xmin;  n: total sample size.
    ks_distance: KS distance between the tail and the fitted model.
    log_likelihood: maximised log-likelihood of the tail.
    discrete:    whether the integer (Hurwitz zeta) model was used.
    """

    alpha: float
    alpha_stderr: float
    xmin: float
    n_tail: int
    n: int
    ks_distance: float
    log_likelihood: float
    discrete: bool


@dataclass(frozen=True)
class GoodnessOfFit:
    """Bootstrap goodness-of-fit test of a power law (CSN §4.1).

    p_value: fraction of synthetic data sets with KS distance ≥ the observed one.
    ks_distance: the observed KS distance; ks_synthetic: the n_boot synthetic ones.
    """

    p_value: float
    ks_distance: float
    ks_synthetic: np.ndarray
    n_boot: int
    seed: int


@dataclass(frozen=True)
class LikelihoodRatio:
    """Vuong test of the power law against an alternative on the same tail (CSN §5.1, App. C).

    log_ratio:  R = Σ [ln p_PL(x_i) − ln p_alt(x_i)] over the tail (> 0 favours the power law).
    normalized: R / (σ √n), σ² the variance of the pointwise log-ratios; ~N(0,1) when the two
                models are equally good.
    p_value:    erfc(|R| / (σ √(2n))): a small value means the sign of R is significant.
    alternative: "exponential" or "lognormal"; params: its fitted parameters.
    """

    log_ratio: float
    normalized: float
    p_value: float
    alternative: str
    params: dict


# --------------------------------------------------------------------------------------------
# Input checks


def _as_sample(x, discrete: bool) -> np.ndarray:
    x = np.asarray(x, dtype=float).ravel()
    if x.size == 0:
        raise ValueError("powerlaw: empty sample")
    if not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise ValueError("powerlaw: the sample must be finite and positive")
    if discrete and np.any(x != np.round(x)):
        raise ValueError("powerlaw: discrete=True needs integer values (got non-integers)")
    return x


def _tail(x: np.ndarray, xmin: float) -> np.ndarray:
    tail = x[x >= xmin]
    if tail.size < 2:
        raise ValueError(
            f"powerlaw: only {tail.size} values are >= xmin={xmin}; a fit needs at least 2"
        )
    return tail


# --------------------------------------------------------------------------------------------
# Step 1: α̂ for a given x_min


def _continuous_alpha(n: int, sum_log_ratio: float) -> float:
    return 1.0 + n / sum_log_ratio


def _continuous_loglik(n: int, alpha: float, xmin: float, sum_log_ratio: float) -> float:
    # ln p(x) = ln((α−1)/x_min) − α ln(x/x_min)
    return n * np.log((alpha - 1.0) / xmin) - alpha * sum_log_ratio


def _discrete_negloglik(alpha: float, n: int, xmin: float, sum_log: float) -> float:
    return n * np.log(special.zeta(alpha, xmin)) + alpha * sum_log


def _discrete_alpha(n: int, xmin: float, sum_log: float) -> float:
    res = optimize.minimize_scalar(
        _discrete_negloglik,
        bounds=kDiscreteAlphaRange,
        args=(n, xmin, sum_log),
        method="bounded",
        options={"xatol": 1e-9},
    )
    return float(res.x)


def _discrete_alpha_stderr(alpha: float, n: int, xmin: float) -> float:
    # −L''(α) = n d²/dα² ln ζ(α, x_min); central second difference, h chosen so truncation
    # (~h²) and round-off (~1e-16/h²) errors are both ≲ 1e-8.
    h = 1e-4 * max(1.0, alpha - 1.0)
    lz = lambda a: np.log(special.zeta(a, xmin))  # noqa: E731
    curvature = (lz(alpha + h) - 2.0 * lz(alpha) + lz(alpha - h)) / h**2
    return float(1.0 / np.sqrt(n * curvature)) if curvature > 0 else float("nan")


def _ks_continuous(tail_sorted: np.ndarray, xmin: float, alpha: float) -> float:
    n = tail_sorted.size
    model_cdf = 1.0 - (tail_sorted / xmin) ** (1.0 - alpha)
    upper = np.arange(1, n + 1) / n - model_cdf
    lower = model_cdf - np.arange(0, n) / n
    return float(max(upper.max(), lower.max()))


def _ks_discrete(tail: np.ndarray, xmin: float, alpha: float) -> float:
    # Both CDFs are right-continuous steps at the integers, so the sup over x is a max over
    # integers k ≥ x_min. Between two observed values u_i < u_{i+1} the empirical CDF is flat
    # and the model CDF rises, so |difference| peaks at k = u_i or k = u_{i+1} − 1.
    values, counts = np.unique(tail, return_counts=True)
    n = tail.size
    ecdf = np.cumsum(counts) / n
    z_min = special.zeta(alpha, xmin)
    model_at_values = 1.0 - special.zeta(alpha, values + 1.0) / z_min
    model_before_next = 1.0 - special.zeta(alpha, values[1:]) / z_min
    d_values = np.abs(ecdf - model_at_values).max()
    d_gaps = np.abs(ecdf[:-1] - model_before_next).max() if values.size > 1 else 0.0
    return float(max(d_values, d_gaps))


def fit_continuous(x, xmin: float) -> PowerLawFit:
    """Continuous power-law MLE on x ≥ xmin (CSN eqs. 3.1, 3.2)."""
    x = _as_sample(x, discrete=False)
    tail = np.sort(_tail(x, xmin))
    s = float(np.sum(np.log(tail / xmin)))
    if s <= 0:
        raise ValueError(f"powerlaw: all tail values equal xmin={xmin}; α is undefined")
    n = tail.size
    alpha = _continuous_alpha(n, s)
    return PowerLawFit(
        alpha=alpha,
        alpha_stderr=(alpha - 1.0) / np.sqrt(n),
        xmin=float(xmin),
        n_tail=n,
        n=x.size,
        ks_distance=_ks_continuous(tail, xmin, alpha),
        log_likelihood=float(_continuous_loglik(n, alpha, xmin, s)),
        discrete=False,
    )


def fit_discrete(x, xmin: float) -> PowerLawFit:
    """Discrete (integer) power-law MLE on x ≥ xmin, normalised by the Hurwitz zeta (CSN 3.5)."""
    x = _as_sample(x, discrete=True)
    if xmin < 1 or xmin != np.round(xmin):
        raise ValueError(f"powerlaw: discrete xmin must be a positive integer (got {xmin})")
    tail = _tail(x, xmin)
    n = tail.size
    sum_log = float(np.sum(np.log(tail)))
    alpha = _discrete_alpha(n, xmin, sum_log)
    return PowerLawFit(
        alpha=alpha,
        alpha_stderr=_discrete_alpha_stderr(alpha, n, xmin),
        xmin=float(xmin),
        n_tail=n,
        n=x.size,
        ks_distance=_ks_discrete(tail, xmin, alpha),
        log_likelihood=float(-_discrete_negloglik(alpha, n, xmin, sum_log)),
        discrete=True,
    )


# --------------------------------------------------------------------------------------------
# Step 2: x_min by minimum KS distance


def _xmin_candidates(
    x_sorted: np.ndarray, min_tail: int, max_candidates: Optional[int]
) -> np.ndarray:
    """Indices of the first occurrence of each distinct value leaving ≥ min_tail points,
    thinned to at most ``max_candidates`` evenly spaced in rank."""
    _, first = np.unique(x_sorted, return_index=True)
    first = first[x_sorted.size - first >= min_tail]
    if max_candidates is not None and first.size > max_candidates:
        pick = np.unique(np.round(np.linspace(0, first.size - 1, max_candidates)).astype(int))
        first = first[pick]
    return first


def fit_powerlaw(
    x,
    discrete: bool = False,
    xmin: Optional[float] = None,
    min_tail: int = kDefaultMinTail,
    max_candidates: Optional[int] = None,
) -> PowerLawFit:
    """Fit a power law; x_min by minimum KS distance over the observed values unless given.

    Every distinct observed value that leaves at least ``min_tail`` points in the tail is a
    candidate (CSN §3.3). The scan costs O(n²) for n distinct values (~0.3 s at n = 10⁴);
    ``max_candidates`` thins the candidates to that many, evenly spaced in rank, which resolves
    x_min to ~n/max_candidates ranks and makes bootstraps of large samples affordable.
    Raises when no candidate exists (sample smaller than min_tail).
    """
    x = _as_sample(x, discrete)
    if xmin is not None:
        return fit_discrete(x, xmin) if discrete else fit_continuous(x, xmin)
    xs = np.sort(x)
    candidates = _xmin_candidates(xs, min_tail, max_candidates)
    if candidates.size == 0:
        raise ValueError(
            f"powerlaw: {xs.size} samples is fewer than min_tail={min_tail}; lower min_tail "
            "or pass xmin"
        )
    logs = np.log(xs)
    suffix_log = np.cumsum(logs[::-1])[::-1]  # Σ_{i≥k} ln x_i
    best_d, best_k = np.inf, -1
    for k in candidates:
        n_k = xs.size - k
        if discrete:
            alpha = _discrete_alpha(n_k, xs[k], suffix_log[k])
            d = _ks_discrete(xs[k:], xs[k], alpha)
        else:
            s = suffix_log[k] - n_k * logs[k]
            if s <= 0:
                continue
            alpha = _continuous_alpha(n_k, s)
            d = _ks_continuous(xs[k:], xs[k], alpha)
        if d < best_d:
            best_d, best_k = d, k
    if best_k < 0:
        raise ValueError("powerlaw: no usable xmin candidate (all tail values are equal)")
    return fit_discrete(xs, xs[best_k]) if discrete else fit_continuous(xs, xs[best_k])


# --------------------------------------------------------------------------------------------
# Step 3: bootstrap goodness of fit


def sample_powerlaw(
    rng: np.random.Generator, n: int, alpha: float, xmin: float, discrete: bool = False
) -> np.ndarray:
    """n draws from the power law p(x) ∝ x^(−α), x ≥ xmin.

    Continuous: inverse CDF x = xmin (1 − r)^(−1/(α−1)). Discrete: exact inverse of
    P(X ≥ k) = ζ(α, k)/ζ(α, xmin) by bracketing and integer bisection (CSN App. D gives only an
    approximation).
    """
    if alpha <= 1:
        raise ValueError(f"sample_powerlaw: alpha must exceed 1 (got {alpha})")
    r = rng.random(n)
    if not discrete:
        return xmin * (1.0 - r) ** (-1.0 / (alpha - 1.0))
    # The draw is the smallest integer k ≥ xmin with CDF(k) ≥ r, i.e. with
    # ζ(α, k + 1) ≤ (1 − r) ζ(α, xmin). Start from CSN's approximation and bracket it.
    target = (1.0 - r) * special.zeta(alpha, xmin)
    lo = np.full(n, float(xmin))
    guess = np.floor((xmin - 0.5) * (1.0 - r) ** (-1.0 / (alpha - 1.0)) + 0.5)
    hi = np.maximum(guess, xmin)
    while True:  # grow hi until it brackets
        short = special.zeta(alpha, hi + 1.0) > target
        if not np.any(short):
            break
        hi = np.where(short, 2.0 * hi + 1.0, hi)
    # Invariant: answer in [lo, hi] and ζ(α, hi + 1) ≤ target.
    while np.any(hi > lo):
        mid = np.floor(0.5 * (lo + hi))
        ok = special.zeta(alpha, mid + 1.0) <= target
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid + 1.0)
    return hi


def bootstrap_gof(
    x,
    fit: Optional[PowerLawFit] = None,
    n_boot: int = 1000,
    seed: int = 0,
    discrete: bool = False,
    fixed_xmin: bool = False,
    min_tail: int = kDefaultMinTail,
    max_candidates: Optional[int] = None,
) -> GoodnessOfFit:
    """Semi-parametric bootstrap p-value of a power-law fit (CSN §4.1).

    Each synthetic set has n = len(x) points: with probability n_tail/n a point is drawn from
    the fitted power law, otherwise it is drawn uniformly (with replacement) from the observed
    values below x_min. The set is refitted exactly as the data were — x_min rescanned by KS
    unless ``fixed_xmin`` — and p is the fraction of sets with D ≥ D_observed. CSN recommend
    n_boot ≈ 2500 for p to ±0.01; a few hundred resolve the p ≤ 0.1 decision.

    ``fit`` defaults to ``fit_powerlaw(x, discrete, min_tail=min_tail,
    max_candidates=max_candidates)``; pass the same scan settings that produced ``fit``.
    """
    x = _as_sample(x, discrete)
    if n_boot < 1:
        raise ValueError(f"bootstrap_gof: n_boot must be >= 1 (got {n_boot})")
    if fit is None:
        fit = fit_powerlaw(
            x, discrete=discrete, min_tail=min_tail, max_candidates=max_candidates
        )
    rng = np.random.default_rng(seed)
    body = x[x < fit.xmin]
    n = x.size
    p_tail = fit.n_tail / n
    d_syn = np.empty(n_boot)
    for b in range(n_boot):
        n_from_tail = rng.binomial(n, p_tail) if body.size else n
        synthetic = np.concatenate(
            (
                sample_powerlaw(rng, n_from_tail, fit.alpha, fit.xmin, discrete),
                rng.choice(body, size=n - n_from_tail, replace=True) if body.size else [],
            )
        )
        if fixed_xmin:
            refit = fit_powerlaw(synthetic, discrete, xmin=fit.xmin)
        else:
            refit = fit_powerlaw(
                synthetic,
                discrete,
                min_tail=min(min_tail, synthetic.size),
                max_candidates=max_candidates,
            )
        d_syn[b] = refit.ks_distance
    p = float(np.mean(d_syn >= fit.ks_distance))
    return GoodnessOfFit(p, fit.ks_distance, d_syn, n_boot, seed)


# --------------------------------------------------------------------------------------------
# Step 4: likelihood ratios against alternatives


def _powerlaw_logpdf(tail: np.ndarray, fit: PowerLawFit) -> np.ndarray:
    if fit.discrete:
        return -fit.alpha * np.log(tail) - np.log(special.zeta(fit.alpha, fit.xmin))
    return np.log((fit.alpha - 1.0) / fit.xmin) - fit.alpha * np.log(tail / fit.xmin)


def fit_exponential(tail: np.ndarray, xmin: float, discrete: bool):
    """MLE exponential p(x) ∝ e^(−λx) on x ≥ xmin; returns (λ, pointwise log-pdf).

    Continuous: λ = 1 / (mean(x) − xmin). Discrete (geometric on the integers ≥ xmin):
    p(k) = (1 − e^(−λ)) e^(−λ(k − xmin)), λ = ln(1 + 1/(mean(x) − xmin)).
    """
    excess = float(np.mean(tail) - xmin)
    if excess <= 0:
        raise ValueError("powerlaw: all tail values equal xmin; no exponential fit")
    lam = float(np.log1p(1.0 / excess)) if discrete else 1.0 / excess
    return lam, _exponential_logpdf(tail, xmin, lam, discrete)


def _exponential_logpdf(x, xmin, lam, discrete):
    norm = np.log(-np.expm1(-lam)) if discrete else np.log(lam)
    return norm - lam * (x - xmin)


def _lognormal_logpdf(tail, xmin, mu, sigma, discrete):
    if discrete:
        # Lognormal mass on [k − ½, k + ½), renormalised over k ≥ xmin (telescopes to the
        # survival at xmin − ½). log S(a) − log S(b) done in logs to keep far tails finite.
        log_s = lambda v: special.log_ndtr(-(np.log(v) - mu) / sigma)  # noqa: E731
        ls_lo, ls_hi = log_s(tail - 0.5), log_s(tail + 0.5)
        log_mass = ls_lo + np.log(-np.expm1(ls_hi - ls_lo))
        return log_mass - log_s(xmin - 0.5)
    z = (np.log(tail) - mu) / sigma
    log_norm = special.log_ndtr(-(np.log(xmin) - mu) / sigma)
    return -np.log(tail * sigma * np.sqrt(2.0 * np.pi)) - 0.5 * z**2 - log_norm


def fit_lognormal(tail: np.ndarray, xmin: float, discrete: bool):
    """MLE lognormal truncated at xmin; returns ((μ, σ), pointwise log-pdf).

    Maximised numerically (Nelder–Mead on μ, ln σ) from the untruncated estimates. When the
    tail looks like a power law the optimum runs off to μ → −∞, σ → ∞, where the truncated
    lognormal becomes a power law itself (CSN §5.1: such comparisons come out inconclusive,
    R ≈ 0). μ is bounded 100 σ₀ below ln x_min to keep the search finite.
    """
    logs = np.log(tail)
    mu0, s0 = float(np.mean(logs)), float(max(np.std(logs), 1e-3))
    mu_floor = float(np.log(xmin)) - 100.0 * s0

    def nll(p):
        mu, log_sigma = p
        if mu < mu_floor or not -10.0 < log_sigma < 10.0:
            return np.inf
        v = _lognormal_logpdf(tail, xmin, mu, np.exp(log_sigma), discrete)
        total = -np.sum(v)
        return total if np.isfinite(total) else np.inf

    res = optimize.minimize(
        nll,
        x0=[mu0, np.log(s0)],
        method="Nelder-Mead",
        options={"xatol": 1e-8, "fatol": 1e-10, "maxiter": 4000},
    )
    mu, sigma = float(res.x[0]), float(np.exp(res.x[1]))
    return (mu, sigma), _lognormal_logpdf(tail, xmin, mu, sigma, discrete)


def likelihood_ratio(x, fit: PowerLawFit, alternative: str) -> LikelihoodRatio:
    """Vuong's test of the fitted power law against "exponential" or "lognormal" (CSN §5.1).

    The alternative is fitted by MLE to the same tail x ≥ fit.xmin, normalised on that range.
    """
    x = _as_sample(x, fit.discrete)
    tail = _tail(x, fit.xmin)
    if alternative == "exponential":
        lam, alt = fit_exponential(tail, fit.xmin, fit.discrete)
        params = {"lambda": lam}
    elif alternative == "lognormal":
        (mu, sigma), alt = fit_lognormal(tail, fit.xmin, fit.discrete)
        params = {"mu": mu, "sigma": sigma}
    else:
        raise ValueError(
            f"likelihood_ratio: alternative must be 'exponential' or 'lognormal' "
            f"(got {alternative!r})"
        )
    ell = _powerlaw_logpdf(tail, fit) - alt
    n = ell.size
    r = float(np.sum(ell))
    sigma = float(np.std(ell))
    if sigma == 0:
        return LikelihoodRatio(r, 0.0, 1.0, alternative, params)
    normalized = r / (sigma * np.sqrt(n))
    p = float(special.erfc(abs(r) / (sigma * np.sqrt(2.0 * n))))
    return LikelihoodRatio(r, float(normalized), p, alternative, params)
