"""Local pressure PDFs, tensile fraction and binned power-law fits (MODEL.md §9)."""

import unittest

import numpy as np

from rods_analysis import pressure


def pareto(rng, n, beta, p_min=1.0):
    """Density ∝ P^(−β) for P ≥ p_min (inverse CDF)."""
    return p_min * (1.0 - rng.random(n)) ** (-1.0 / (beta - 1.0))


def stress_field(rng, shape, beta, n_tensile, n_zero):
    """σ = −P on a [n_samples, nz, nx] grid: Pareto pressures, then n_tensile cells made
    tensile (σ > 0) and n_zero cells set to exactly 0, at random positions."""
    n = int(np.prod(shape))
    p = pareto(rng, n, beta)
    cells = rng.permutation(n)
    p[cells[:n_tensile]] = -rng.uniform(0.1, 5.0, n_tensile)
    p[cells[n_tensile : n_tensile + n_zero]] = 0.0
    return (-p).reshape(shape)


class PressurePdfTest(unittest.TestCase):
    shape = (200, 10, 10)  # 200 samples of the default 10 × 10 grid

    def setUp(self):
        rng = np.random.default_rng(80)
        self.sigma_xx = stress_field(rng, self.shape, 3.0, n_tensile=3000, n_zero=1000)
        self.sigma_zz = stress_field(rng, self.shape, 2.2, n_tensile=500, n_zero=0)

    def test_fractions_counted_apart(self):
        pdf_x, pdf_z = pressure.pressure_pdfs(self.sigma_xx, self.sigma_zz)
        self.assertEqual(pdf_x.n_values, 20_000)
        self.assertAlmostEqual(pdf_x.tensile_fraction, 0.15)
        self.assertAlmostEqual(pdf_x.zero_fraction, 0.05)
        self.assertAlmostEqual(pdf_x.positive_fraction, 0.80)
        self.assertAlmostEqual(pdf_z.tensile_fraction, 0.025)
        self.assertEqual(int(pdf_x.pdf.counts.sum()), 16_000)  # only P > 0 is binned

    def test_pressure_is_minus_stress(self):
        p_x, p_z = pressure.local_pressures(self.sigma_xx, self.sigma_zz)
        np.testing.assert_array_equal(p_x, -self.sigma_xx.ravel())
        np.testing.assert_array_equal(p_z, -self.sigma_zz.ravel())

    def test_binned_exponents_recovered(self):
        # On log bins a pure power law has bin-averaged density ∝ centre^(−β) exactly, so the
        # fit is unbiased; 3 fit standard errors (themselves estimated from ~14 bins, ±20 %).
        pdf_x, pdf_z = pressure.pressure_pdfs(self.sigma_xx, self.sigma_zz)
        for pdf, beta in ((pdf_x, 3.0), (pdf_z, 2.2)):
            for weighted in (True, False):
                with self.subTest(beta=beta, weighted=weighted):
                    fit = pressure.fit_binned_power_law(pdf.pdf, 2.0, 50.0, weighted=weighted)
                    self.assertGreaterEqual(fit.n_bins, 10)
                    self.assertLess(abs(fit.exponent - beta), 3.0 * fit.exponent_stderr, fit)
                    self.assertLess(fit.exponent_stderr, 0.15)

    def test_rejects_mismatched_fields(self):
        with self.assertRaises(ValueError):
            pressure.local_pressures(self.sigma_xx, self.sigma_zz[:, :5])
        with self.assertRaises(ValueError):
            pressure.local_pressures(self.sigma_xx[0], self.sigma_zz[0])

    def test_fit_needs_three_bins(self):
        pdf_x, _ = pressure.pressure_pdfs(self.sigma_xx, self.sigma_zz)
        with self.assertRaises(ValueError):
            pressure.fit_binned_power_law(pdf_x.pdf, 2.0, 2.5)


if __name__ == "__main__":
    unittest.main()
