"""Per-stage averages and up/down pairing on synthetic μ staircases (MODEL.md §9)."""

import unittest

import numpy as np

from rods_analysis import hysteresis


def protocol_mu_schedule():
    """The 29 stage values of MODEL.md §9: up as 0.10 + 0.05 k, down as 0.80 − 0.05 k, so the
    two branches carry different round-off (e.g. 0.10 + 0.05·2 ≠ 0.80 − 0.05·12)."""
    up = [0.10 + 0.05 * k for k in range(15)]
    down = [0.80 - 0.05 * k for k in range(1, 15)]
    return up + down


class StageAveragesTest(unittest.TestCase):
    def test_branch_means_and_settle_time(self):
        # Stages 0.10, 0.15, 0.20, 0.15, 0.10, 2000 samples each (Δt = 0.1). The observable is
        # μ on the way up and μ + 0.5 on the way down, plus white noise σ = 0.1, and 1000 for
        # the first 100 samples of each stage (the relaxation the settle time must drop).
        rng = np.random.default_rng(120)
        levels = [0.10, 0.15, 0.20, 0.15, 0.10]
        n = 2_000
        mu = np.repeat(levels, n)
        t = np.arange(mu.size) * 0.1
        truth = np.repeat([0.10, 0.15, 0.20, 0.65, 0.60], n)
        x = truth + 0.1 * rng.standard_normal(mu.size)
        for k in range(len(levels)):
            x[k * n : k * n + 100] = 1000.0
        stages = hysteresis.stage_averages(t, mu, {"x": x}, settle_time=10.0)
        self.assertEqual([s.direction for s in stages], [1, 1, 1, -1, -1])
        for s, want in zip(stages, [0.10, 0.15, 0.20, 0.65, 0.60]):
            a = s.averages["x"]
            self.assertEqual(a.n_samples, n - 100)
            # White noise: stderr ≈ 0.1/√1900 = 0.0023; the mean lies within 4 of them.
            self.assertLess(abs(a.mean - want), 4.0 * a.stderr)
            self.assertLess(a.stderr, 0.003)
        unsettled = hysteresis.stage_averages(t, mu, {"x": x}, settle_time=0.0)
        self.assertGreater(unsettled[0].averages["x"].mean, 40.0)

        pairs = hysteresis.pair_branches(stages)
        self.assertEqual([p.mu for p in pairs], [0.10, 0.15, 0.20])
        self.assertIsNone(pairs[2].down)
        mu_tab, up, up_err, down, down_err = hysteresis.branch_table(pairs, "x")
        np.testing.assert_allclose(down[:2] - up[:2], [0.5, 0.5], atol=0.02)
        self.assertTrue(np.isnan(down[2]) and np.isnan(down_err[2]))

    def test_model_protocol_pairs_fourteen_stages(self):
        schedule = protocol_mu_schedule()
        self.assertGreater(len(set(schedule)), 15)  # the round-off the pairing must absorb
        n = 64
        mu = np.repeat(schedule, n)
        t = np.arange(mu.size) * 0.1
        x = np.random.default_rng(121).standard_normal(mu.size)
        stages = hysteresis.stage_averages(t, mu, {"q": x}, min_blocks=8)
        self.assertEqual(len(stages), 29)
        pairs = hysteresis.pair_branches(stages)
        self.assertEqual(len(pairs), 15)
        both = [p for p in pairs if p.up is not None and p.down is not None]
        self.assertEqual(len(both), 14)
        self.assertEqual([p.mu for p in pairs if p.down is None], [0.8])
        for p in both:
            self.assertLess(p.up.t_start, p.down.t_start)

    def test_two_cycles_are_refused(self):
        mu = np.repeat([0.1, 0.2, 0.1, 0.2, 0.1], 50)
        t = np.arange(mu.size) * 0.1
        stages = hysteresis.stage_averages(t, mu, {"q": np.zeros(mu.size)})
        with self.assertRaises(ValueError):
            hysteresis.pair_branches(stages)

    def test_settle_longer_than_stage_is_an_error(self):
        mu = np.repeat([0.1, 0.2], 10)
        t = np.arange(20) * 0.1
        with self.assertRaises(ValueError):
            hysteresis.stage_averages(t, mu, {"q": np.zeros(20)}, settle_time=5.0)


if __name__ == "__main__":
    unittest.main()
