"""Pearson correlations, stage segmentation and per-stage correlations (MODEL.md §9)."""

import unittest

import numpy as np
from scipy import stats

from rods_analysis import correlations as corr


class PearsonTest(unittest.TestCase):
    def test_bivariate_normal_with_known_correlation(self):
        # Asymptotic σ(r) = (1 − ρ²)/√n = 0.0143 for ρ = 0.6, n = 2000; 3σ tolerance.
        rho, n = 0.6, 2_000
        xy = np.random.default_rng(90).multivariate_normal([0, 0], [[1, rho], [rho, 1]], size=n)
        c = corr.pearson(xy[:, 0], xy[:, 1])
        self.assertLess(abs(c.r - rho), 3.0 * (1.0 - rho**2) / np.sqrt(n))
        ref = stats.pearsonr(xy[:, 0], xy[:, 1])
        self.assertAlmostEqual(c.r, ref[0], places=12)
        self.assertLess(c.p_value, 1e-50)

    def test_p_value_agrees_with_scipy_for_weak_correlation(self):
        rng = np.random.default_rng(91)
        x = rng.standard_normal(200)
        y = 0.1 * x + rng.standard_normal(200)
        c = corr.pearson(x, y)
        ref = stats.pearsonr(x, y)
        self.assertAlmostEqual(c.p_value, ref[1], places=10)
        self.assertGreater(corr.pearson(x, y, n_effective=20).p_value, c.p_value)

    def test_independent_pair_is_uncorrelated(self):
        rng = np.random.default_rng(92)
        c = corr.pearson(rng.standard_normal(5_000), rng.standard_normal(5_000))
        self.assertLess(abs(c.r), 3.0 / np.sqrt(5_000))


class StagesTest(unittest.TestCase):
    def test_staircase_segmentation(self):
        mu = np.repeat([0.10, 0.15, 0.20, 0.15], 10)
        mu[12] += 1e-13  # round-off inside a stage does not split it
        stages = corr.constant_stages(mu)
        bounds = [(s.start, s.stop) for s in stages]
        self.assertEqual(bounds, [(0, 10), (10, 20), (20, 30), (30, 40)])
        self.assertEqual([round(s.mu, 9) for s in stages], [0.10, 0.15, 0.20, 0.15])
        mu[15] += 1e-6  # a real change does
        self.assertEqual(len(corr.constant_stages(mu)), 6)

    def test_central_derivative_second_order(self):
        t = np.linspace(0.0, 2.0, 201)
        d = corr.central_derivative(t, np.sin(t))
        # Error of the central difference: h² |y'''| / 6 ≤ 0.01² / 6.
        np.testing.assert_allclose(d, np.cos(t[1:-1]), atol=0.01**2 / 6 * 1.01)


class StageCorrelationsTest(unittest.TestCase):
    n = 8_000  # samples per stage
    def make_series(self):
        """Two stages of 20 periods each, 8000 samples per stage (400 per period).

        Stage μ = 0.1: σ_zz = +Q; stage μ = 0.2: σ_zz = −Q (pooled, r would be ~0).
        σ_xx = sin ωt and Q = 0.5 + 0.3 cos² ωt. With c = cos, s = sin of a uniform phase:
          Q & σ_xx:               r = 0 (odd against even);
          Q & |dσ_xx/dt| = ω|c|:  r = corr(c², |c|) = (1/(3π)) / √(1/8 · (1/2 − 4/π²)) = 0.9752;
          |dQ/dt| = 0.3ω|sin 2ωt| & ω|c|:
                                  r = (4/(3π) − 4/π²) / (1/2 − 4/π²) = 0.2020.
        """
        n = self.n
        t = np.arange(2 * n) * 0.01
        omega = 2 * np.pi * 20 / (n * 0.01)
        s_xx = np.sin(omega * t)
        q = 0.5 + 0.3 * np.cos(omega * t) ** 2
        mu = np.repeat([0.1, 0.2], n)
        s_zz = np.where(mu < 0.15, q, -q)
        return t, mu, q, s_xx, s_zz

    def test_per_stage_correlations(self):
        t, mu, q, s_xx, s_zz = self.make_series()
        res = corr.stage_correlations(t, mu, q, s_xx, s_zz)
        self.assertEqual([round(r.stage.mu, 9) for r in res], [0.1, 0.2])
        var_abs_c = 0.5 - 4 / np.pi**2
        r_q_dxx = (1 / (3 * np.pi)) / np.sqrt(var_abs_c / 8)
        r_dq_dxx = (4 / (3 * np.pi) - 4 / np.pi**2) / var_abs_c
        # Tolerance 0.003: central differences at 400 samples per period scale a derivative by
        # 1 − (ωh)²/6 (no effect on r), and the sample averages of |c| and |sin 2ωt| over whole
        # periods converge like 1/(samples per period): measured 0.0039 at 100, 0.0003 at 1000.
        for r, sign in zip(res, (1.0, -1.0)):
            self.assertAlmostEqual(r.q_sigma_zz.r, sign, places=12)
            self.assertLess(abs(r.q_sigma_xx.r), 0.003)
            self.assertLess(abs(r.q_abs_dsigma_xx.r - r_q_dxx), 0.003, r.q_abs_dsigma_xx)
            self.assertLess(abs(r.abs_dq_abs_dsigma_xx.r - r_dq_dxx), 0.003, r.abs_dq_abs_dsigma_xx)
            self.assertEqual(r.q_abs_dsigma_xx.n, self.n - 2)

    def test_settle_time_drops_start_of_each_stage(self):
        t, mu, q, s_xx, s_zz = self.make_series()
        s_zz = s_zz.copy()
        s_zz[self.n : self.n + 50] = 50.0  # a relaxation spike after the μ step
        spoiled = corr.stage_correlations(t, mu, q, s_xx, s_zz)[1]
        self.assertGreater(spoiled.q_sigma_zz.r, -0.9)
        clean = corr.stage_correlations(t, mu, q, s_xx, s_zz, settle_time=0.6)[1]
        self.assertAlmostEqual(clean.q_sigma_zz.r, -1.0, places=12)
        self.assertAlmostEqual(clean.t_start, self.n * 0.01 + 0.6, places=9)


if __name__ == "__main__":
    unittest.main()
