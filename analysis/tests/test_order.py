"""Q PDF, Q*, laminar periods and log-binned PDFs on constructed data (MODEL.md §9)."""

import unittest

import numpy as np
from scipy.stats import norm

from rods_analysis import order


def bimodal_q(rng, n, w_disordered=0.3):
    """Q from 0.7 N(0.9, 0.03) + 0.3 N(0.6, 0.05), kept inside [0, 1]."""
    ordered = rng.random(n) >= w_disordered
    q = np.where(ordered, rng.normal(0.9, 0.03, n), rng.normal(0.6, 0.05, n))
    return q[(q >= 0.0) & (q <= 1.0)]


class QPdfTest(unittest.TestCase):
    def test_density_integrates_to_one(self):
        q = bimodal_q(np.random.default_rng(1), 10_000)
        pdf = order.q_pdf(q, bins=50)
        self.assertAlmostEqual(float(np.sum(pdf.density) * 0.02), 1.0, places=12)
        self.assertEqual(int(pdf.counts.sum()), q.size)

    def test_rejects_values_outside_unit_interval(self):
        with self.assertRaises(ValueError):
            order.q_pdf(np.array([0.5, 1.2]))


class QStarTest(unittest.TestCase):
    def test_secondary_maximum_of_bimodal_pdf(self):
        # Expected position: the secondary maximum of the mixture smoothed by the rule's
        # Gaussian (σ = 0.02 added in quadrature), found on a fine grid. Tolerance 0.015 = one
        # bin (Q* is a bin centre) plus half a bin for sampling noise at n = 10⁵.
        grid = np.linspace(0.0, 1.0, 100_001)
        smooth = 0.7 * norm.pdf(grid, 0.9, np.hypot(0.03, 0.02)) + 0.3 * norm.pdf(
            grid, 0.6, np.hypot(0.05, 0.02)
        )
        peaks = np.flatnonzero((smooth[1:-1] > smooth[:-2]) & (smooth[1:-1] > smooth[2:])) + 1
        expected = grid[peaks[np.argmin(smooth[peaks])]]
        q = bimodal_q(np.random.default_rng(2), 100_000)
        found = order.q_star(q)
        self.assertIsNotNone(found)
        self.assertLess(abs(found - expected), 0.015, (found, expected))

    def test_unimodal_pdf_has_no_q_star(self):
        q = np.random.default_rng(3).normal(0.8, 0.05, 100_000)
        self.assertIsNone(order.q_star(q[(q >= 0) & (q <= 1)]))

    def test_maximum_at_q_equal_one_is_not_q_star(self):
        # Primary peak at 0.8 and a 2 % pile in the last bin [0.99, 1]: after smoothing the last
        # bin is a local maximum ~10 % of the primary, prominent enough, but Q* lies below 1.
        rng = np.random.default_rng(6)
        q = np.concatenate((rng.normal(0.8, 0.03, 98_000), rng.uniform(0.99, 1.0, 2_000)))
        q = q[(q >= 0) & (q <= 1)]
        self.assertIsNone(order.q_star(q))
        self.assertIsNotNone(order.q_star(np.concatenate((q, rng.normal(0.6, 0.03, 20_000)))))

    def test_weak_bump_needs_lower_prominence(self):
        # A 2 % component rises ~1.4 % of the primary height above its valley: below the 5 %
        # default, above 0.5 %.
        q = bimodal_q(np.random.default_rng(4), 200_000, w_disordered=0.02)
        self.assertIsNone(order.q_star(q))
        found = order.q_star(q, min_prominence=0.005)
        self.assertIsNotNone(found)
        self.assertLess(abs(found - 0.6), 0.03)


class LaminarPeriodsTest(unittest.TestCase):
    def test_known_periods_and_window_ends_dropped(self):
        dt = 0.1
        t = np.arange(200) * dt
        q = np.full(200, 0.3)
        runs = [(0, 10), (20, 25), (40, 70), (100, 101), (190, 200)]  # [first, stop) samples
        for a, b in runs:
            q[a:b] = 0.9
        # Q* halfway between 0.3 and 0.9: crossings at the midpoints between samples, so each
        # interior run of k samples lasts exactly k·Δt. Runs 0 and 4 touch the ends: dropped.
        starts, ends = order.laminar_intervals(t, q, 0.6)
        np.testing.assert_allclose(starts, [1.95, 3.95, 9.95], atol=1e-12)
        np.testing.assert_allclose(ends, [2.45, 6.95, 10.05], atol=1e-12)
        np.testing.assert_allclose(order.laminar_periods(t, q, 0.6), [0.5, 3.0, 0.1], atol=1e-12)

    def test_crossings_interpolated_on_nonuniform_grid(self):
        # Q rises linearly 0 → 1 on [0, 2] and falls back on [2, 4] (sampled irregularly);
        # Q > 0.25 from t = 0.5 to t = 3.5 exactly.
        t = np.array([0.0, 0.3, 0.7, 1.6, 2.0, 2.9, 3.2, 3.8, 4.0])
        q = np.where(t <= 2.0, t / 2.0, (4.0 - t) / 2.0)
        np.testing.assert_allclose(order.laminar_periods(t, q, 0.25), [3.0], atol=1e-12)

    def test_level_equal_to_q_star_is_not_above(self):
        # Sample 1 sits exactly at Q*: not above, so it forms no period ("Q > Q*").
        t = np.arange(5.0)
        q = np.array([0.1, 0.5, 0.1, 0.9, 0.1])
        np.testing.assert_allclose(order.laminar_periods(t, q, 0.5), [1.0], atol=1e-12)

    def test_no_interior_period(self):
        t = np.arange(10.0)
        self.assertEqual(order.laminar_periods(t, np.full(10, 0.9), 0.5).size, 0)
        self.assertEqual(order.laminar_periods(t, np.full(10, 0.1), 0.5).size, 0)


class LogBinnedPdfTest(unittest.TestCase):
    def test_matches_exact_bin_probabilities_of_a_pareto_sample(self):
        # Continuous power law α = 2.5, x_min = 1: P(X > x) = x^(−1.5). Each bin's count is
        # Poisson around n·ΔP (binomial, but ΔP ≪ 1): |count − n ΔP| < 4 √(n ΔP) for bins
        # expecting ≥ 20 counts (a 4σ bound over ≲ 20 bins).
        rng = np.random.default_rng(5)
        n, bpd = 100_000, 5
        x = (1.0 - rng.random(n)) ** (-1.0 / 1.5)
        pdf = order.log_binned_pdf(x, bins_per_decade=bpd)
        edges_lo = pdf.centres / 10.0 ** (0.5 / bpd)
        edges_hi = pdf.centres * 10.0 ** (0.5 / bpd)
        expected = n * (edges_lo ** -1.5 - edges_hi ** -1.5)
        self.assertAlmostEqual(float(np.sum(pdf.density * (edges_hi - edges_lo))), 1.0, places=10)
        self.assertEqual(int(pdf.counts.sum()), n)
        self.assertAlmostEqual(edges_lo[0], 1.0, places=12)  # bins sit on powers of 10^(1/5)
        big = expected >= 20
        self.assertGreater(np.count_nonzero(big), 10)
        z = (pdf.counts[big] - expected[big]) / np.sqrt(expected[big])
        self.assertLess(np.max(np.abs(z)), 4.0, z)

    def test_rejects_non_positive_values(self):
        with self.assertRaises(ValueError):
            order.log_binned_pdf(np.array([1.0, 0.0, 2.0]))


if __name__ == "__main__":
    unittest.main()
