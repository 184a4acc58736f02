"""The study's measurements (measures.py) on constructed runs with known answers."""

import unittest

import numpy as np

from rods_analysis import measures, study, timeseries
from rods_analysis.runs import Grid, Run

kDt = 0.1
kScale = study.scale_with(study.SCALES["ci"], n_boot=20, min_tail=50)


def make_spec(name, kind, t_start, ell0=4.0, a=1.0, mu=0.0, seed=1, settle=0.0, until=None):
    params = {"Lx": 20.0, "Lz": 20.0, "ell0": ell0, "a": a, "mu": mu, "seed": seed}
    return study.RunSpec(name, kind, params, until or 1e9, t_start, (), settle)


def make_run(t, grid=None, **series):
    n = t.size
    base = {
        "Q": np.ones(n), "mu": np.zeros(n), "n_rods": np.full(n, 100.0),
        "sigma_paper_xx": np.zeros(n), "sigma_paper_zz": np.zeros(n),
        "n_columns": np.full(n, 20.0), "mean_length": np.full(n, 6.0),
    }
    base.update({k: np.asarray(v, dtype=float) for k, v in series.items()})
    return Run("synthetic", {"Lx": 20.0, "Lz": 20.0}, t, base, grid)


class CombineTest(unittest.TestCase):
    def test_one_seed_keeps_its_block_error(self):
        x = np.random.default_rng(1).normal(0.5, 0.1, 4096)
        avg = timeseries.block_average(x)
        e = measures.combine([avg])
        self.assertEqual((e.mean, e.err, e.n_runs), (avg.mean, avg.stderr, 1))

    def test_seed_scatter_wins_when_larger(self):
        # Two seeds at 0.90 and 0.92 with tiny noise: the propagated error (~1e-4) is far
        # below the seed-to-seed one, sd/√2 = 0.01.
        rng = np.random.default_rng(2)
        avgs = [timeseries.block_average(m + 1e-3 * rng.standard_normal(4096)) for m in (0.90, 0.92)]
        e = measures.combine(avgs)
        self.assertAlmostEqual(e.mean, 0.91, places=4)
        self.assertAlmostEqual(e.err, 0.01, delta=5e-4)


class ScanTest(unittest.TestCase):
    def test_transient_is_dropped_and_seeds_are_grouped(self):
        t = np.arange(0, 200, kDt)
        pairs = []
        for seed, level in ((1, 0.8), (2, 0.82)):
            q = np.where(t < 50, 0.1, level)  # the filling transient must not enter
            pairs.append((make_spec(f"s{seed}", "scan", 50.0, seed=seed), make_run(t, Q=q)))
        pairs.append((make_spec("other", "scan", 50.0, ell0=2.0), make_run(t, Q=np.full(t.size, 0.3))))
        points = measures.scan_points(pairs)
        self.assertEqual([(p.ell0, len(p.runs)) for p in points], [(2.0, 1), (4.0, 2)])
        self.assertAlmostEqual(points[1].values["Q"].mean, 0.81, places=12)
        self.assertAlmostEqual(points[0].values["Q"].mean, 0.3, places=12)


def staircase(levels, n_per_stage):
    mu = np.repeat(levels, n_per_stage)
    return np.arange(mu.size) * kDt, mu


class CycleTest(unittest.TestCase):
    def setUp(self):
        levels = [0.1, 0.2, 0.3, 0.2, 0.1]
        t, mu = staircase(levels, 500)
        # σ_xx: −μ on the way up, −μ − 1 on the way down; 100 samples of relaxation per stage.
        down = np.repeat([0, 0, 0, 1, 1], 500).astype(bool)
        sxx = -mu - down + 1e-3 * np.random.default_rng(3).standard_normal(mu.size)
        for k in range(len(levels)):
            sxx[k * 500 : k * 500 + 100] = 50.0
        self.t, self.mu, self.sxx = t, mu, sxx
        self.spec = make_spec("cycle", "cycle", t_start=0.0, settle=10.0)
        self.run = make_run(t, mu=mu, sigma_paper_xx=sxx, Q=0.9 + 0.01 * sxx)

    def test_branches_pair_stages_by_mu(self):
        res = measures.cycle_result([(self.spec, self.run)])
        self.assertEqual([(s.mu, s.direction) for s in res.stages],
                         [(0.1, 1), (0.2, 1), (0.3, 1), (0.2, -1), (0.1, -1)])
        mu, um, ue, dm, de = measures.branches(res, "sigma_paper_xx")
        np.testing.assert_allclose(mu, [0.1, 0.2, 0.3])
        np.testing.assert_allclose(um, [-0.1, -0.2, -0.3], atol=1e-3)
        np.testing.assert_allclose(dm[:2], [-1.1, -1.2], atol=1e-3)
        self.assertTrue(np.isnan(dm[2]))  # the turning stage has no down partner

    def test_pearson_rows_per_stage_with_branch_labels(self):
        long_spec = make_spec("long", "long", t_start=0.0)
        t = np.arange(0, 100, kDt)
        q = np.sin(t)
        long_run = make_run(t, Q=q, sigma_paper_xx=2 * q, sigma_paper_zz=-q)
        rows = measures.pearson_rows([(self.spec, self.run), (long_spec, long_run)])
        self.assertEqual([(r.run, r.direction) for r in rows],
                         [("cycle", 1)] * 3 + [("cycle", -1)] * 2 + [("long", 0)])
        for r in rows[:5]:
            self.assertEqual(r.n, 400)  # 500 per stage less the 10 time units of settling
            self.assertAlmostEqual(r.q_sigma_xx, 1.0, places=9)  # Q is affine in σ_xx
        self.assertAlmostEqual(rows[-1].q_sigma_xx, 1.0, places=12)
        self.assertAlmostEqual(rows[-1].q_sigma_zz, -1.0, places=12)


class LaminarTest(unittest.TestCase):
    def test_laminar_periods_and_exponent_are_recovered(self):
        # Ordered stretches of power-law length (β = 2.5, τ ≥ 5) separated by drops of 2 time
        # units to a noise-free plateau Q = 0.452: the PDF of Q has its secondary maximum in the
        # bin [0.45, 0.46), so Q* = 0.455 lies just above the plateau and every drop crosses it
        # exactly twice.
        rng = np.random.default_rng(4)
        n = 400
        tau_true = 5.0 * (1.0 - rng.random(n)) ** (-1.0 / 1.5)
        pieces = [np.full(20, 0.452)]
        for tau in tau_true:
            m = int(round(tau / kDt))
            pieces.append(np.clip(0.98 + 0.005 * rng.standard_normal(m), 0, 1))
            pieces.append(np.full(20, 0.452))
        q = np.concatenate(pieces)
        t = np.arange(q.size) * kDt
        spec = make_spec("long", "long", t_start=0.0, mu=0.5)
        (res,) = measures.laminar_results([(spec, make_run(t, Q=q, mu=np.full(q.size, 0.5)))], kScale)
        self.assertTrue(res.q_star_found)
        self.assertAlmostEqual(res.q_star, 0.455, places=9)
        self.assertEqual(res.tau.size, n)
        # Each period: its m samples above Q* plus the two interpolated crossings, 1 sample in all
        # (a ramp of one sample from 0.452 to ~0.98 crosses 0.455 right after its start).
        m = np.round(tau_true / kDt)
        np.testing.assert_allclose(res.tau, (m - 1) * kDt + 2 * kDt * (1 - 0.003 / 0.528), atol=2e-3)
        self.assertLess(abs(res.fit.alpha - 2.5), 3 * res.fit.alpha_stderr + 0.05)
        self.assertEqual(res.gof.n_boot, 20)

    def test_fallback_when_the_pdf_is_unimodal(self):
        t = np.arange(0, 100, kDt)
        q = 1.0 - 1e-6 * np.random.default_rng(5).random(t.size)
        spec = make_spec("long", "long", t_start=0.0, mu=0.8)
        (res,) = measures.laminar_results([(spec, make_run(t, Q=q))], kScale)
        self.assertFalse(res.q_star_found)
        self.assertEqual(res.q_star, measures.kQStarFallback)
        self.assertEqual(res.tau.size, 0)
        self.assertIsNone(res.fit)
        self.assertIn("stayed above Q*", res.note)


class FieldTest(unittest.TestCase):
    def test_pressure_fractions_and_profile(self):
        t = np.arange(0, 50, 1.0)
        z = np.array([-7.5, -2.5, 2.5, 7.5])
        x = np.array([-5.0, 5.0])
        shape = (t.size, z.size, x.size)
        # σ_zz(z) = −(L² − z²) with L = 10, the same in both columns; σ_xx = −1 except one
        # column that is tensile (+1) in 1 of every 5 samples: tensile fraction 1/10.
        szz = np.broadcast_to(-(100.0 - z**2)[None, :, None], shape).copy()
        sxx = -np.ones(shape)
        sxx[::5, :, 0] = 1.0
        grid = Grid(t, x, z, sxx, szz, np.zeros(shape))
        spec = make_spec("long", "long", t_start=0.0, mu=0.5)
        pairs = [(spec, make_run(t.repeat(1), grid=grid))]
        (p,) = measures.pressure_results(pairs)
        self.assertAlmostEqual(p.px.tensile_fraction, 0.1, places=12)
        self.assertEqual(p.pz.tensile_fraction, 0.0)
        # ρ = 100 rods × 6 / 400; P0 = ½ · ½ ρ a (a + μ) L² (paper = Love/2).
        self.assertAlmostEqual(p.p0, 0.25 * 1.5 * 1.0 * 1.5 * 100.0, places=9)
        (prof,) = measures.profile_results(pairs, study.scale_with(kScale, profile_mu=()))
        np.testing.assert_allclose(prof.p_zz, 100.0 - z**2)
        np.testing.assert_allclose(prof.err, 0.0, atol=1e-9)
        self.assertAlmostEqual(prof.rho, 1.5)


if __name__ == "__main__":
    unittest.main()
