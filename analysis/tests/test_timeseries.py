"""Block averaging against the closed-form error of an AR(1) process (MODEL.md §9)."""

import unittest

import numpy as np
from scipy.signal import lfilter

from rods_analysis import timeseries


def ar1(rng, n, phi):
    """Stationary AR(1) x_i = φ x_{i−1} + ε_i, ε ~ N(0, 1); marginal σ² = 1/(1 − φ²)."""
    x0 = rng.standard_normal() / np.sqrt(1.0 - phi**2)
    x = lfilter([1.0], [1.0, -phi], rng.standard_normal(n))
    return x + x0 * phi ** np.arange(1, n + 1)


def ar1_stderr(n, phi):
    """Large-n standard error of the mean: σ/√n · √((1 + φ)/(1 − φ))."""
    sigma = 1.0 / np.sqrt(1.0 - phi**2)
    return sigma / np.sqrt(n) * np.sqrt((1.0 + phi) / (1.0 - phi))


class DropTransientTest(unittest.TestCase):
    def test_keeps_samples_from_t0_on_and_aligns_series(self):
        t = np.arange(0.0, 10.0, 0.5)
        x = 2.0 * t
        tk, xk = timeseries.drop_transient(t, x, t0=3.0)
        self.assertEqual(tk[0], 3.0)  # t == t0 is kept
        self.assertEqual(tk.size, 14)
        np.testing.assert_array_equal(xk, 2.0 * tk)

    def test_rejects_series_of_other_length(self):
        with self.assertRaises(ValueError):
            timeseries.drop_transient(np.arange(5.0), np.arange(4.0), t0=1.0)


class BlockAverageTest(unittest.TestCase):
    n = 2**18

    def test_ar1_error_matches_closed_form(self):
        # Tolerance 20 % for the plateau rule: the chosen level has ≥ 128 blocks here, so its
        # error estimate has a relative statistical error 1/√(2 n_blocks) ≤ 6.3 %, and the
        # finite-block bias of AR(1), 1 − s_b²/s_∞² ≈ 2φ/((1 − φ²) b) ≈ 9.5/b for φ = 0.9, is
        # ≤ 4 % in s for b ≥ 128: 20 % is > 3 combined σ. The max rule takes the largest of ~8
        # noisy levels, the longest with 32 blocks (12.7 % each): it may exceed the truth by up
        # to ~3 × 12.7 %, so it gets 40 % upwards, and is never below the plateau choice.
        for phi, seed in ((0.9, 11), (0.5, 12)):
            with self.subTest(phi=phi):
                x = ar1(np.random.default_rng(seed), self.n, phi)
                expected = ar1_stderr(self.n, phi)
                b = timeseries.block_average(x, rule="plateau")
                self.assertTrue(b.converged)
                self.assertGreaterEqual(b.n_samples // b.block_size, 128)
                self.assertLess(abs(b.stderr / expected - 1.0), 0.20, (b.stderr, expected))
                m = timeseries.block_average(x, rule="max")
                self.assertGreaterEqual(m.stderr, b.stderr)
                self.assertLess(m.stderr / expected, 1.40)
                # The mean of a zero-mean process lies within 4 standard errors of 0.
                self.assertLess(abs(b.mean), 4.0 * expected)

    def test_naive_error_is_too_small_for_correlated_data(self):
        # Guards the test above: the level-0 (naive) error is off by √19 ≈ 4.4 for φ = 0.9,
        # so a blocking that stopped at block size 1 would fail it.
        x = ar1(np.random.default_rng(13), self.n, 0.9)
        b = timeseries.block_average(x)
        self.assertEqual(b.block_sizes[0], 1)
        self.assertLess(b.stderrs[0] / ar1_stderr(self.n, 0.9), 0.3)
        self.assertGreater(b.block_size, 16)

    def test_white_noise_error_is_naive_error(self):
        x = np.random.default_rng(14).standard_normal(self.n)
        b = timeseries.block_average(x)
        self.assertLess(abs(b.stderr * np.sqrt(self.n) - 1.0), 0.20)

    def test_short_series_is_flagged_unconverged(self):
        b = timeseries.block_average(np.arange(10.0), min_blocks=32)
        self.assertFalse(b.converged)
        self.assertAlmostEqual(b.mean, 4.5)
        self.assertAlmostEqual(b.stderr, np.std(np.arange(10.0), ddof=1) / np.sqrt(10))

    def test_time_average_uses_only_the_window(self):
        t = np.arange(0.0, 100.0, 0.1)
        x = np.where(t < 50.0, 0.0, 1.0) + 0.01 * np.sin(t)
        a = timeseries.time_average(t, x, t_start=50.0, t_end=80.0)
        window = (t >= 50.0) & (t < 80.0)
        self.assertEqual(a.n_samples, np.count_nonzero(window))
        self.assertAlmostEqual(a.mean, float(np.mean(x[window])), places=12)
        with self.assertRaises(ValueError):
            timeseries.time_average(t, x, t_start=200.0)


if __name__ == "__main__":
    unittest.main()
