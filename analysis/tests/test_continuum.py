"""Continuum references of MODEL.md §9 against hand-computed values and sampling."""

import unittest

import numpy as np
from scipy import integrate, stats

from rods_analysis import continuum


class StressProfileTest(unittest.TestCase):
    # ρ = 0.8, a = 0.5, μ = 0.2, L = 27.5, z = 10: z² − L² = 100 − 756.25 = −656.25.
    # (a ≠ 1, so that a (a + μ) and a² are told apart from (1 + μ) and a.)
    def test_inertial_profile_by_hand(self):
        # ½ · 0.8 · 0.5 · (0.5 + 0.2) · (−656.25) = 0.14 · (−656.25) = −91.875
        sigma = continuum.love_stress_zz(10.0, 0.8, 0.5, 0.2, 27.5)
        self.assertAlmostEqual(float(sigma), -91.875, places=10)

    def test_overdamped_profile_by_hand(self):
        # ½ · 0.8 · 0.2 · 0.5 · (−656.25) = 0.04 · (−656.25) = −26.25
        sigma = continuum.love_stress_zz_overdamped(10.0, 0.8, 0.5, 0.2, 27.5)
        self.assertAlmostEqual(float(sigma), -26.25, places=10)

    def test_zero_at_open_ends_and_central_pressure(self):
        z = np.array([-27.5, 27.5])
        at_ends = continuum.love_stress_zz(z, 0.8, 0.5, 0.2, 27.5)
        np.testing.assert_allclose(at_ends, 0.0, atol=1e-12)
        # P0 = 0.14 · 756.25 = 105.875 with inertia, 0.04 · 756.25 = 30.25 overdamped.
        self.assertAlmostEqual(continuum.central_pressure(0.8, 0.5, 0.2, 27.5), 105.875, places=10)
        self.assertAlmostEqual(
            continuum.central_pressure(0.8, 0.5, 0.2, 27.5, inertia=False), 30.25, places=10
        )

    def test_profile_balances_inertia_and_drag(self):
        # dσ_zz/dz = ρ (a² + μ a) z = 0.8 · (0.25 + 0.1) z: the load per unit length of the
        # expanding slab (central difference exact for a quadratic).
        z = np.linspace(-20.0, 20.0, 9)
        h = 1e-3
        f = lambda v: continuum.love_stress_zz(v, 0.8, 0.5, 0.2, 27.5)  # noqa: E731
        np.testing.assert_allclose((f(z + h) - f(z - h)) / (2 * h), 0.28 * z, atol=1e-8)

    def test_mass_density(self):
        self.assertAlmostEqual(continuum.mass_density([1.0, 2.0, 3.0], 2.0, 3.0), 1.0)


class UniformZPressureTest(unittest.TestCase):
    p0 = 363.0

    def test_pdf_integrates_to_one(self):
        f0 = lambda p: float(continuum.uniform_z_pressure_pdf(p, self.p0))  # noqa: E731
        total, _ = integrate.quad(f0, 0.0, self.p0, limit=200)
        self.assertAlmostEqual(total, 1.0, places=6)

    def test_hand_values(self):
        # F0(0) = 1/(2 P0); F0(¾ P0) = 1/(2 P0 · ½) = 1/P0; CDF(¾ P0) = 1 − ½.
        pdf = lambda p: float(continuum.uniform_z_pressure_pdf(p, self.p0))  # noqa: E731
        cdf = lambda p: float(continuum.uniform_z_pressure_cdf(p, self.p0))  # noqa: E731
        self.assertAlmostEqual(pdf(0.0), 1 / (2 * self.p0))
        self.assertAlmostEqual(pdf(0.75 * self.p0), 1 / self.p0)
        self.assertAlmostEqual(cdf(0.75 * self.p0), 0.5)
        self.assertEqual(pdf(1.1 * self.p0), 0.0)
        self.assertEqual(cdf(-1.0), 0.0)
        self.assertEqual(cdf(2 * self.p0), 1.0)

    def test_cdf_is_integral_of_pdf(self):
        for p in (0.1, 0.5, 0.9, 0.999):
            f0 = lambda v: float(continuum.uniform_z_pressure_pdf(v, 1.0))  # noqa: E731
            val, _ = integrate.quad(f0, 0.0, p)
            self.assertAlmostEqual(val, float(continuum.uniform_z_pressure_cdf(p, 1.0)), places=8)

    def test_matches_pressure_sampled_at_uniform_z(self):
        # P = P0 (1 − z²/L²), z uniform: a KS test must accept F0 (p ~ U(0,1) under the
        # null; a fixed seed fails with probability 1 %), and reject a 5 % wrong P0 (D ≈ 0.025
        # against a critical 0.0058 at n = 10⁵).
        L = 27.5
        z = np.random.default_rng(130).uniform(-L, L, 100_000)
        p = self.p0 * (1.0 - z**2 / L**2)
        good = stats.kstest(p, lambda v: continuum.uniform_z_pressure_cdf(v, self.p0))
        self.assertGreater(good.pvalue, 0.01)
        bad = stats.kstest(p, lambda v: continuum.uniform_z_pressure_cdf(v, 1.05 * self.p0))
        self.assertLess(bad.pvalue, 1e-6)


if __name__ == "__main__":
    unittest.main()
