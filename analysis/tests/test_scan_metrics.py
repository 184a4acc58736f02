"""The scan's numbers on constructed series with known answers, their formatting and tables."""

import math
import os
import tempfile
import unittest

import numpy as np

from rods_analysis import scan_metrics as sm


def record(t, q, n=None, nc=None, px=None, pz=None, dt=2e-4):
    t = np.asarray(t, dtype=float)
    full = lambda v, default: np.full(t.size, default, float) if v is None else np.asarray(v, float)
    return sm.Record(t, np.asarray(q, float), full(n, 100.0), full(nc, 55.0), full(px, 1.0),
                     full(pz, 2.0), {"dt": dt})


class WindowTest(unittest.TestCase):
    def test_second_half_never_before_20(self):
        self.assertEqual(sm.window_start(150), 75)
        self.assertEqual(sm.window_start(41), 20.5)
        self.assertEqual(sm.window_start(30), 20)
        # A run that ends before t = 20 uses its second half.
        self.assertEqual(sm.window_start(20), 10)
        self.assertEqual(sm.window_start(4), 2)

    def test_mask_includes_both_ends_despite_rounding(self):
        t = np.cumsum(np.full(1500, 0.1))  # 0.1, …, 150 with summation error
        keep = sm.window_mask(t, 75.0, 150.0)
        self.assertEqual(int(keep.sum()), 751)


class QStatisticsTest(unittest.TestCase):
    # 10 samples at 0.8, 40 at 0.95, 50 at 1: mean (8 + 38 + 50)/100 = 0.96; 10 % below 0.9;
    # numpy's linear 10th percentile sits at rank 0.1 (n − 1) = 9.9, between q[9] = 0.8 and
    # q[10] = 0.95: 0.8 + 0.9 × 0.15 = 0.935.
    q = np.array([0.8] * 10 + [0.95] * 40 + [1.0] * 50)

    def test_closed_forms(self):
        rng = np.random.default_rng(3)
        shuffled = rng.permutation(self.q)  # order does not matter for any of them
        self.assertAlmostEqual(sm.percentile(shuffled), 0.935, places=12)
        self.assertAlmostEqual(sm.fraction_below(shuffled), 0.10, places=12)
        mean, se, _ = sm.mean_and_error(shuffled)
        self.assertAlmostEqual(mean, 0.96, places=12)
        self.assertGreater(se, 0)

    def test_threshold_is_strict(self):
        self.assertEqual(sm.fraction_below([0.9, 0.9, 0.95, 0.5]), 0.25)
        self.assertEqual(sm.fraction_below([0.2, 0.3], threshold=0.25), 0.5)

    def test_block_error_of_white_noise_is_sigma_over_root_n(self):
        sigma, n = 0.3, 2 ** 15
        x = np.random.default_rng(11).normal(0.5, sigma, n)
        mean, se, plateau = sm.mean_and_error(x)
        # Level 0 is the plateau of uncorrelated data; a longer level is off by at most its own
        # noise, 1/sqrt(2 (32 − 1)) = 13 % at the shortest allowed count of blocks.
        self.assertLess(abs(se / (sigma / math.sqrt(n)) - 1), 0.15)
        self.assertTrue(plateau)
        self.assertLess(abs(mean - 0.5), 4 * sigma / math.sqrt(n))

    def test_block_error_of_correlated_noise_is_not_the_naive_one(self):
        # AR(1) with ρ = 0.9: the error of the mean is σ_x/√n × √((1 + ρ)/(1 − ρ)) = 4.36 × naive.
        rho, n = 0.9, 2 ** 16
        rng = np.random.default_rng(5)
        e = rng.normal(0, 1, n)
        x = np.empty(n)
        x[0] = e[0]
        for k in range(1, n):
            x[k] = rho * x[k - 1] + math.sqrt(1 - rho ** 2) * e[k]
        _, se, _ = sm.mean_and_error(x)
        exact = math.sqrt((1 + rho) / (1 - rho) / n)
        self.assertLess(abs(se / exact - 1), 0.25)

    def test_empty_window(self):
        for f in (sm.percentile, sm.fraction_below):
            self.assertTrue(math.isnan(f([])))
        self.assertTrue(all(math.isnan(v) for v in sm.mean_and_range([])))
        mean, se, plateau = sm.mean_and_error([])
        self.assertTrue(math.isnan(mean) and math.isnan(se) and not plateau)

    def test_range(self):
        self.assertEqual(sm.mean_and_range([55, 54, 57, 54]), (55.0, 54.0, 57.0))


class PressureSourceTest(unittest.TestCase):
    def test_paper_normalization_first(self):
        names = ["Q", "pressure_x", "pressure_z", "sigma_paper_xx", "sigma_love_xx"]
        self.assertEqual(sm.pressure_source(names, "x"), ("pressure_x", 1.0))
        self.assertEqual(sm.pressure_source(["sigma_paper_zz", "sigma_love_zz"], "z"),
                         ("sigma_paper_zz", -1.0))
        self.assertEqual(sm.pressure_source(["sigma_love_xx"], "x"), ("sigma_love_xx", -0.5))
        self.assertIsNone(sm.pressure_source(["Q"], "z"))


class RunMetricsTest(unittest.TestCase):
    def test_a_finished_run_uses_its_second_half(self):
        t = np.round(np.arange(1, 1501) * 0.1, 10)
        q = np.where(t < 75, 0.5, 1 - 1e-5)
        q[t >= 149] = 0.85                          # the last 11 samples: t = 149 … 150
        nc = np.where(t < 100, 54.0, 56.0)
        row = sm.metrics("v-l4-mu0.45-s1", "v", 4.0, 0.45, 1, 150.0, "done",
                         record(t, q, n=np.arange(1500), nc=nc, px=np.full(1500, 3.0)))
        self.assertEqual((row.window_from, row.window_to, row.samples), (75.0, 150.0, 751))
        self.assertFalse(row.partial)
        self.assertAlmostEqual(row.q_mean, (740 * (1 - 1e-5) + 11 * 0.85) / 751, places=12)
        self.assertAlmostEqual(row.q_frac_below, 11 / 751, places=12)
        self.assertAlmostEqual(row.q_min, 0.85)
        self.assertAlmostEqual(row.n_mean, np.mean(np.arange(749, 1500)))
        self.assertEqual((row.nc_min, row.nc_max), (54.0, 56.0))
        self.assertAlmostEqual(row.nc_mean, (250 * 54 + 501 * 56) / 751)
        self.assertEqual((row.px_mean, row.pz_mean), (3.0, 2.0))
        self.assertEqual(row.t_reached, 150.0)

    def test_a_stopped_run_uses_what_exists_and_the_step_it_stopped_at(self):
        t = np.round(np.arange(1, 44) * 0.1, 10)   # samples to t = 4.3
        row = sm.metrics("r", "v", 4.0, 0.6, 1, 150.0, "stopped", record(t, np.full(43, 0.7)),
                         "simulation stopped: step 22000: overlap 0.205 d exceeds max_overlap",
                         failed_step=22000)
        self.assertAlmostEqual(row.t_reached, 4.4)
        self.assertTrue(row.partial)
        self.assertEqual((row.window_from, row.window_to), (2.15, 4.3))
        self.assertEqual(row.samples, 22)
        self.assertEqual(row.q_frac_below, 1.0)
        self.assertEqual(sm.status_text(row),
                         "stopped at t ≈ 4.4: overlap 0.205 d exceeds max_overlap")

    def test_no_record_or_no_samples(self):
        row = sm.metrics("r", "v", 4.0, 0.6, 1, 150.0, "not started", None)
        self.assertEqual((row.samples, row.t_reached), (0, 0.0))
        self.assertTrue(math.isnan(row.q_mean))
        empty = record([], [])
        row = sm.metrics("r", "v", 4.0, 0.6, 1, 150.0, "stopped", empty, "m", failed_step=133)
        self.assertAlmostEqual(row.t_reached, 133 * 2e-4)
        self.assertEqual(sm.md_row(row)[7], "—")


class FormatTest(unittest.TestCase):
    def test_q_near_one_shows_its_distance_from_one(self):
        self.assertEqual(sm.fmt_q(0.9962, 0.0004), "0.9962 ± 0.0004")
        self.assertEqual(sm.fmt_q(0.99997), "1 − 3.0e-05")
        self.assertNotEqual(sm.fmt_q(0.99997), sm.fmt_q(1.0))
        self.assertEqual(sm.fmt_q(0.99997, 4e-6, plateau=False), "1 − 3.0e-05 ± 4.0e-06*")
        self.assertEqual(sm.fmt_q(0.999), "0.9990")
        self.assertEqual(sm.fmt_q(float("nan"), 0.1), "—")

    def test_numbers(self):
        self.assertEqual(sm.fmt_number(123.4), "123")
        self.assertEqual(sm.fmt_number(2.63), "2.63")
        self.assertEqual(sm.fmt_number(0.0123), "0.0123")
        self.assertEqual(sm.fmt_number(-4.2e-5), "-4.20e-05")
        self.assertEqual(sm.fmt_number(12345.0), "1.23e+04")
        self.assertEqual(sm.fmt_number(0.0), "0")

    def test_rodd_messages_are_shortened(self):
        m = ("simulation stopped: step 22000: overlap 0.205 d exceeds max_overlap = 0.2 between "
             "rods 4 and 5 (delta 0.205); the time step is too large (decrease dt); the last "
             "checkpoint stays valid")
        self.assertEqual(sm.short_message(m), "overlap 0.205 d exceeds max_overlap = 0.2 between "
                                              "rods 4 and 5 (delta 0.205)")


class TableTest(unittest.TestCase):
    def rows(self):
        t = np.round(np.arange(1, 301) * 0.1, 10)
        rows = []
        for variant, ell0, mu in (("b", 2.0, 0.8), ("a", 4.0, 0.45), ("a", 2.0, 0.8), ("a", 2.0, 0.0)):
            rows.append(sm.metrics(f"{variant}-{ell0}-{mu}", variant, ell0, mu, 1, 30.0, "done",
                                   record(t, np.full(300, 1 - 2e-5))))
        rows.append(sm.metrics("c", "c", 4.0, 0.1, 1, 30.0, "failed", None, "config: a | b"))
        return rows

    def test_csv_and_markdown(self):
        with tempfile.TemporaryDirectory() as d:
            sm.write_csv(self.rows(), os.path.join(d, "scan.csv"))
            table = sm.read_csv(os.path.join(d, "scan.csv"))
            self.assertEqual([(r["variant"], r["ell0"], r["mu"]) for r in table],
                             [("a", "2", "0"), ("a", "2", "0.8"), ("a", "4", "0.45"),
                              ("b", "2", "0.8"), ("c", "4", "0.1")])
            self.assertEqual(float(table[0]["q_mean"]), 1 - 2e-5)
            self.assertEqual(table[4]["q_mean"], "")
            self.assertEqual(table[0]["window_from"], "20")
            sm.write_markdown(self.rows(), os.path.join(d, "scan.md"), ["made by a test"],
                              ["contact_sheet.png"], {"a": "first"})
            with open(os.path.join(d, "scan.md"), encoding="utf-8") as f:
                text = f.read()
            lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
            self.assertEqual(len(lines), 1 + 5)
            self.assertTrue(lines[1].startswith("| a | 2 | 0 | 1 | 30 | done | 20–30 | 1 − 2.0e-05"))
            self.assertIn("config: a \\| b", lines[5])
            self.assertEqual(lines[5].count(" | "), len(sm.kMdColumns) - 1)
            self.assertIn("- `a`: first", text)
            self.assertIn("[contact_sheet.png](contact_sheet.png)", text)


if __name__ == "__main__":
    unittest.main()
