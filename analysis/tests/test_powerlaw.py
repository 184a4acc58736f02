"""Clauset–Shalizi–Newman power-law fits on samples with known answers (MODEL.md §9).

Seeds are fixed. Where a p-value is tested on data drawn under the null, it is uniform on
[0, 1] by construction, so single draws are replaced by several independent ones and a
count whose chance of failing is stated.
"""

import unittest

import numpy as np
from scipy import integrate, special, stats

from rods_analysis import powerlaw as pl


def flat_body_sample(rng, n, alpha, xmin):
    """Density ∝ 1 on (0, xmin), ∝ (x/xmin)^(−α) above: continuous at xmin, but no power law
    below it. Masses xmin and xmin/(α − 1): the tail holds the fraction 1/α."""
    n_tail = rng.binomial(n, 1.0 / alpha)
    body = rng.uniform(0.0, xmin, n - n_tail)
    return np.concatenate((body[body > 0], pl.sample_powerlaw(rng, n_tail, alpha, xmin)))


class ContinuousFitTest(unittest.TestCase):
    def test_alpha_recovered_within_three_standard_errors(self):
        # σ(α̂) = (α − 1)/√n = 0.015 at n = 10⁴; α̂ is asymptotically normal (CSN eq. 3.2).
        x = pl.sample_powerlaw(np.random.default_rng(10), 10_000, 2.5, 1.0)
        fit = pl.fit_continuous(x, 1.0)
        self.assertAlmostEqual(fit.alpha_stderr, (fit.alpha - 1.0) / 100.0, places=12)
        self.assertLess(abs(fit.alpha - 2.5), 3.0 * fit.alpha_stderr, fit)
        scanned = pl.fit_powerlaw(x)
        self.assertLess(abs(scanned.alpha - 2.5), 3.0 * scanned.alpha_stderr, scanned)

    def test_mle_formula_by_hand(self):
        # x = 1, e, e² with x_min = 1: Σ ln(x/x_min) = 3, n = 3, so α̂ = 1 + 3/3 = 2 and
        # σ = 1/√3.
        fit = pl.fit_continuous(np.exp([0.0, 1.0, 2.0]), 1.0)
        self.assertAlmostEqual(fit.alpha, 2.0, places=14)
        self.assertAlmostEqual(fit.alpha_stderr, 1.0 / np.sqrt(3.0), places=14)
        # ln L = n ln((α−1)/x_min) − α Σ ln(x/x_min) = 0 − 2·3 = −6
        self.assertAlmostEqual(fit.log_likelihood, -6.0, places=12)

    def test_ks_distance_agrees_with_scipy(self):
        x = pl.sample_powerlaw(np.random.default_rng(11), 2_000, 2.2, 3.0)
        fit = pl.fit_continuous(x, 3.0)
        cdf = lambda v: 1.0 - (v / 3.0) ** (1.0 - fit.alpha)  # noqa: E731
        self.assertAlmostEqual(fit.ks_distance, stats.kstest(x, cdf).statistic, places=12)

    def test_xmin_found_above_a_flat_body(self):
        # Above the true x_min every tail is a pure power law, so the KS minimum wanders
        # upwards by chance (CSN Fig. 4 shows the same skew); below it the flat body is
        # detected. Calibration over 30 seeds at n = 5000: x̂min in [8.95, 15.1], median 9.74.
        # So: the median of 15 independent estimates within 10 % of x_min, none below
        # 0.85 x_min (the body would then bias α̂), and α̂ within 3σ in at least 14 of 15
        # (a 3σ miss has probability 0.3 % each).
        xmins, good_alpha = [], 0
        for seed in range(15):
            y = flat_body_sample(np.random.default_rng(100 + seed), 5_000, 2.5, 10.0)
            fit = pl.fit_powerlaw(y, max_candidates=400)
            xmins.append(fit.xmin)
            good_alpha += abs(fit.alpha - 2.5) < 3.0 * fit.alpha_stderr
        self.assertLess(abs(np.median(xmins) / 10.0 - 1.0), 0.10, xmins)
        self.assertGreater(min(xmins), 8.5, xmins)
        self.assertGreaterEqual(good_alpha, 14)

    def test_pdf_is_normalised(self):
        fit = pl.fit_continuous(pl.sample_powerlaw(np.random.default_rng(12), 500, 2.5, 2.0), 2.0)
        f = lambda v: np.exp(pl._powerlaw_logpdf(np.array([v]), fit))[0]  # noqa: E731
        total, _ = integrate.quad(f, 2.0, np.inf)
        self.assertAlmostEqual(total, 1.0, places=8)


class DiscreteFitTest(unittest.TestCase):
    def test_sampler_hits_zeta_probabilities(self):
        # P(X = k) = k^(−α)/ζ(α, 1). Binomial σ of a frequency: √(p(1−p)/n); 4σ bound.
        n = 100_000
        x = pl.sample_powerlaw(np.random.default_rng(20), n, 2.5, 1.0, discrete=True)
        self.assertTrue(np.all(x == np.round(x)) and x.min() == 1.0)
        for k in (1, 2, 3, 10):
            p = k**-2.5 / special.zeta(2.5, 1.0)
            self.assertLess(abs(np.mean(x == k) - p), 4.0 * np.sqrt(p * (1 - p) / n), k)

    def test_alpha_recovered_within_three_standard_errors(self):
        x = pl.sample_powerlaw(np.random.default_rng(21), 10_000, 2.5, 1.0, discrete=True)
        fit = pl.fit_discrete(x, 1.0)
        self.assertLess(abs(fit.alpha - 2.5), 3.0 * fit.alpha_stderr, fit)
        # The continuous formula on the same integers is far off at x_min = 1 (CSN §3.1):
        # the discrete treatment matters, and the test would catch a mix-up.
        self.assertGreater(abs(pl.fit_continuous(x, 1.0).alpha - 2.5), 10 * fit.alpha_stderr)

    def test_discrete_stderr_is_fisher_information(self):
        # For this exponential family −L''(α)/n = Var_α(ln X): sum it over k ≤ 10⁶ (the rest
        # of the series weighs < 10⁻⁸) and compare with the finite-difference curvature.
        x = pl.sample_powerlaw(np.random.default_rng(24), 1_000, 2.5, 2.0, discrete=True)
        fit = pl.fit_discrete(x, 2.0)
        k = np.arange(2.0, 1e6)
        p = k ** -fit.alpha / special.zeta(fit.alpha, 2.0)
        var_log = np.sum(p * np.log(k) ** 2) - np.sum(p * np.log(k)) ** 2
        self.assertAlmostEqual(fit.alpha_stderr * np.sqrt(fit.n_tail * var_log), 1.0, places=4)
        # And it predicts the spread of α̂ over repeated samples: the std of 100 estimates has
        # a relative error 1/√198 = 7 %; 3σ = 21 %.
        alphas = []
        for seed in range(200, 300):
            y = pl.sample_powerlaw(np.random.default_rng(seed), 1_000, 2.5, 2.0, discrete=True)
            alphas.append(pl.fit_discrete(y, 2.0).alpha)
        self.assertLess(abs(np.std(alphas, ddof=1) / fit.alpha_stderr - 1.0), 0.21)

    def test_ks_distance_equals_brute_force_over_integers(self):
        # A sampled tail, and a sparse one whose largest deviation lies in the gap 3…49 where
        # no value was observed (a KS over the observed values only would miss it).
        sampled = pl.sample_powerlaw(np.random.default_rng(22), 300, 2.0, 2.0, discrete=True)
        sparse = np.array([2.0, 2.0, 50.0, 50.0])
        for x in (sampled, sparse):
            fit = pl.fit_discrete(x, 2.0)
            k = np.arange(2.0, x.max() + 1.0)
            ecdf = np.array([np.mean(x <= v) for v in k])
            model = 1.0 - special.zeta(fit.alpha, k + 1.0) / special.zeta(fit.alpha, 2.0)
            deviation = np.abs(ecdf - model)
            self.assertAlmostEqual(fit.ks_distance, float(deviation.max()), places=12)
        self.assertNotIn(k[np.argmax(deviation)], sparse)  # the sparse case peaks in the gap

    def test_pmfs_are_normalised(self):
        x = pl.sample_powerlaw(np.random.default_rng(23), 2_000, 2.3, 3.0, discrete=True)
        fit = pl.fit_discrete(x, 3.0)
        k = np.arange(3.0, 2e6)
        self.assertAlmostEqual(float(np.exp(pl._powerlaw_logpdf(k, fit)).sum()), 1.0, places=4)
        lam, _ = pl.fit_exponential(x[x >= 3], 3.0, True)
        p_exp = np.exp(pl._exponential_logpdf(k[:20_000], 3.0, lam, True))
        self.assertAlmostEqual(float(p_exp.sum()), 1.0, places=10)
        # The continuous densities integrate to 1 on [x_min, ∞).
        f_exp = lambda v: np.exp(pl._exponential_logpdf(v, 3.0, lam, False))  # noqa: E731
        f_ln = lambda v: np.exp(pl._lognormal_logpdf(v, 3.0, 1.0, 1.5, False))  # noqa: E731
        self.assertAlmostEqual(integrate.quad(f_exp, 3.0, np.inf)[0], 1.0, places=8)
        self.assertAlmostEqual(integrate.quad(f_ln, 3.0, np.inf)[0], 1.0, places=8)
        p_ln = np.exp(pl._lognormal_logpdf(k[:200_000], 3.0, 1.0, 1.5, True))
        self.assertAlmostEqual(float(p_ln.sum()), 1.0, places=6)


class BootstrapTest(unittest.TestCase):
    def test_true_power_law_is_not_rejected(self):
        # Under the null p is ~uniform, so any one seed rejects (p ≤ 0.1) with probability 0.1.
        # Five independent samples: P(≥ 3 rejections) = 0.86 %.
        rejected = 0
        for seed in range(5):
            x = pl.sample_powerlaw(np.random.default_rng(30 + seed), 2_000, 2.5, 1.0)
            gof = pl.bootstrap_gof(x, n_boot=50, seed=seed, max_candidates=100)
            rejected += gof.p_value <= 0.1
        self.assertLessEqual(rejected, 2)

    def test_exponential_is_rejected(self):
        # A scan allowed to pick a tail of a few dozen points finds a stretch of the
        # exponential short enough to pass for a power law (CSN §4.1 on small n_tail); a tail
        # of ≥ 10 % of the data spans enough curvature. Calibration (8 seeds, n = 5000): p = 0
        # every time; observed D ≈ 0.04 against synthetic D ≈ 0.015 ± 0.005.
        for seed in range(3):
            x = 1.0 + np.random.default_rng(40 + seed).exponential(1.0, 5_000)
            gof = pl.bootstrap_gof(x, n_boot=40, seed=seed, min_tail=500, max_candidates=100)
            self.assertLess(gof.p_value, 0.05, seed)
        # With x_min fixed at the known lower bound the whole curvature is in the tail.
        fit = pl.fit_powerlaw(x, xmin=1.0)
        gof = pl.bootstrap_gof(x, fit=fit, n_boot=40, seed=1, fixed_xmin=True)
        self.assertLess(gof.p_value, 0.05)

    def test_discrete_power_law_is_not_rejected_and_exponential_is(self):
        p_values = []
        for seed in range(3):
            x = pl.sample_powerlaw(np.random.default_rng(50 + seed), 2_000, 2.5, 1.0, True)
            p_values.append(
                pl.bootstrap_gof(x, n_boot=25, seed=seed, discrete=True, max_candidates=20).p_value
            )
        self.assertLessEqual(sum(p <= 0.1 for p in p_values), 1, p_values)  # P(≥2 of 3) = 2.8 %
        geometric = np.random.default_rng(53).geometric(0.3, 2_000).astype(float)
        fit = pl.fit_powerlaw(geometric, discrete=True, xmin=1.0)
        gof = pl.bootstrap_gof(
            geometric, fit=fit, n_boot=25, seed=3, discrete=True, fixed_xmin=True
        )
        self.assertLess(gof.p_value, 0.05)

    def test_deterministic_given_seed(self):
        x = pl.sample_powerlaw(np.random.default_rng(60), 500, 2.5, 1.0)
        a = pl.bootstrap_gof(x, n_boot=10, seed=7)
        b = pl.bootstrap_gof(x, n_boot=10, seed=7)
        c = pl.bootstrap_gof(x, n_boot=10, seed=8)
        np.testing.assert_array_equal(a.ks_synthetic, b.ks_synthetic)
        self.assertFalse(np.array_equal(a.ks_synthetic, c.ks_synthetic))


class LikelihoodRatioTest(unittest.TestCase):
    def test_power_law_preferred_over_exponential_for_power_law_data(self):
        x = pl.sample_powerlaw(np.random.default_rng(70), 10_000, 2.5, 1.0)
        fit = pl.fit_powerlaw(x, xmin=1.0)
        lr = pl.likelihood_ratio(x, fit, "exponential")
        self.assertGreater(lr.log_ratio, 0.0)
        self.assertGreater(lr.normalized, 3.0)
        self.assertLess(lr.p_value, 1e-3)

    def test_exponential_preferred_for_exponential_data(self):
        x = 1.0 + np.random.default_rng(71).exponential(2.0, 10_000)
        fit = pl.fit_powerlaw(x, xmin=1.0)
        lr = pl.likelihood_ratio(x, fit, "exponential")
        self.assertLess(lr.normalized, -3.0)
        self.assertLess(lr.p_value, 1e-3)
        # The MLE rate: λ̂ = 1/(mean − x_min), σ(λ̂) = λ/√n.
        self.assertLess(abs(lr.params["lambda"] - 0.5), 3.0 * 0.5 / 100.0)

    def test_lognormal_fit_and_preference(self):
        # Lognormal(μ = 0.5, σ = 1) truncated at x_min = e^0.5 (its median): half the sample.
        rng = np.random.default_rng(72)
        x = np.exp(rng.normal(0.5, 1.0, 40_000))
        xmin = float(np.exp(0.5))
        fit = pl.fit_powerlaw(x, xmin=xmin)
        lr = pl.likelihood_ratio(x, fit, "lognormal")
        self.assertLess(lr.normalized, -3.0)
        # Parameter check against the observed Fisher information of the truncated likelihood
        # (central-difference Hessian): within 3σ.
        tail = x[x >= xmin]
        mu, sigma = lr.params["mu"], lr.params["sigma"]
        nll = lambda p: -np.sum(pl._lognormal_logpdf(tail, xmin, p[0], p[1], False))  # noqa
        h = 1e-3
        hess = np.empty((2, 2))
        for i in range(2):
            for j in range(2):
                ei, ej = np.eye(2)[i] * h, np.eye(2)[j] * h
                p0 = np.array([mu, sigma])
                hess[i, j] = (
                    nll(p0 + ei + ej) - nll(p0 + ei - ej) - nll(p0 - ei + ej) + nll(p0 - ei - ej)
                ) / (4 * h * h)
        se = np.sqrt(np.diag(np.linalg.inv(hess)))
        self.assertLess(abs(mu - 0.5), 3 * se[0], (mu, se))
        self.assertLess(abs(sigma - 1.0), 3 * se[1], (sigma, se))

    def test_power_law_not_beaten_by_lognormal_on_power_law_data(self):
        # A truncated lognormal can mimic a power law (μ → −∞), so CSN expect R ≈ 0 or > 0
        # here, never a significant preference for the lognormal.
        x = pl.sample_powerlaw(np.random.default_rng(73), 10_000, 2.5, 1.0)
        lr = pl.likelihood_ratio(x, pl.fit_powerlaw(x, xmin=1.0), "lognormal")
        self.assertFalse(lr.normalized < -2.0 and lr.p_value < 0.05, lr)

    def test_unknown_alternative_is_rejected(self):
        x = pl.sample_powerlaw(np.random.default_rng(74), 100, 2.5, 1.0)
        with self.assertRaises(ValueError):
            pl.likelihood_ratio(x, pl.fit_powerlaw(x, xmin=1.0), "stretched")


if __name__ == "__main__":
    unittest.main()
