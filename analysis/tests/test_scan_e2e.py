"""End to end: ``analysis/scan`` on a tiny grid through the real rodd ($RODD, else the
repository's build/bin/rodd): the table, the pictures, resuming, added points, a longer end time,
a run that stops on a simulation error, a changed variant refused, --report-only, --retry-failed.

A 12 × 20 channel from N0 = 4 rods to t ≤ 6: each run takes well under a second of one core.
"""

import os
import re
import subprocess
import sys
import tempfile
import unittest

from rods_analysis import picture, scan, scan_metrics, scan_pictures

kRepo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
kScan = os.path.join(kRepo, "analysis", "scan")
kRodd = os.environ.get("RODD") or os.path.join(kRepo, "build", "bin", "rodd")
kTiny = 'Lx = 12\nLz = 20\nN0 = {n0}\n[scan]\ndescription = "a tiny channel"\n'
# Fills for one time unit, then a safety bound no contact can meet: rodd stops at t = 1 (step
# 5001) with "overlap ... exceeds max_overlap", exit 70.
kTinyFail = '[scan]\nbase = "tiny"\nset = ["1:max_overlap=0.00001"]\n'


def attempts(out, name):
    with open(os.path.join(out, "runs", name, "rodd.log"), encoding="utf-8") as f:
        return sum(1 for line in f if line.startswith("# "))


class ScanEndToEndTest(unittest.TestCase):
    def setUp(self):
        self.assertTrue(os.access(kRodd, os.X_OK),
                        f"no rodd at {kRodd}: build it (deploy/build.sh, or cmake --build build "
                        "--target rodd) or point RODD= at one; the scan end-to-end test needs it")
        self.tmp = tempfile.TemporaryDirectory()
        self.variants = os.path.join(self.tmp.name, "variants")
        os.makedirs(self.variants)
        self.write_variant("tiny", kTiny.format(n0=4))
        self.write_variant("tiny-fail", kTinyFail)
        self.out = os.path.join(self.tmp.name, "scan")

    def tearDown(self):
        self.tmp.cleanup()

    def write_variant(self, name, text):
        with open(os.path.join(self.variants, name + ".toml"), "w", encoding="utf-8") as f:
            f.write(text)

    def scan(self, *args, rodd=True, env=None):
        cmd = [sys.executable, kScan, "--out", self.out, "--variants-dir", self.variants, *args]
        if rodd:
            cmd += ["--rodd", kRodd]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                              env=env or dict(os.environ))

    def table(self):
        return {r["name"]: r for r in scan_metrics.read_csv(os.path.join(self.out, "scan.csv"))}

    def test_scan_resume_extend_refuse_report_retry(self):
        grid = ["--variants", "tiny,tiny-fail", "--ell0", "2,4", "--mu", "0.1", "--t-end", "4"]
        first = self.scan(*grid)
        self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
        self.assertRegex(first.stdout, r"start tiny-l2-mu0.1-s1 \(until t=4\) \[\d+ s elapsed, ETA")
        rows = self.table()
        names = ["tiny-l2-mu0.1-s1", "tiny-l4-mu0.1-s1", "tiny-fail-l2-mu0.1-s1", "tiny-fail-l4-mu0.1-s1"]
        self.assertEqual(sorted(rows), sorted(names))
        for name in names[:2]:
            r = rows[name]
            self.assertEqual((r["status"], r["t_end"], r["t_reached"]), ("done", "4", "4"), name)
            self.assertEqual((r["window_from"], r["window_to"], r["samples"]), ("2", "4", "21"))
            self.assertTrue(0 < float(r["q_mean"]) <= 1 and float(r["q_se"]) > 0, r)
            self.assertTrue(0 < float(r["q_p10"]) <= float(r["q_mean"]), r)
            self.assertTrue(0 <= float(r["q_frac_below"]) <= 1, r)
            self.assertGreater(float(r["n_mean"]), 4)
            self.assertTrue(1 <= float(r["nc_min"]) <= float(r["nc_mean"]) <= float(r["nc_max"]) <= 12)
            self.assertNotEqual(r["px_mean"], "")
            self.assertNotEqual(r["pz_mean"], "")
        for name in names[2:]:
            r = rows[name]
            self.assertEqual((r["status"], r["partial"]), ("stopped", "true"), name)
            self.assertAlmostEqual(float(r["t_reached"]), 1.0, delta=0.01)
            self.assertIn("exceeds max_overlap = 1e-05", r["message"])
        with open(os.path.join(self.out, "scan.md"), encoding="utf-8") as f:
            md = f.read()
        self.assertIn("| tiny-fail | 2 | 0.1 | 1 | 1 | stopped at t ≈ 1: overlap ", md)
        self.assertIn("- `tiny`: a tiny channel — Lx = 12, Lz = 20, N0 = 4", md)
        for name in names:
            self.assertEqual(picture.png_size(os.path.join(self.out, "q_t", name + ".png")),
                             scan_pictures.kQtSize)
        for v in ("tiny", "tiny-fail"):
            self.assertTrue(os.path.isfile(os.path.join(self.out, "overlays", v + ".png")))
        sheet = os.path.join(self.out, "contact_sheet.png")
        self.assertEqual(picture.png_size(sheet), scan_pictures.contact_sheet_size(4, 1))
        self.assertGreater(os.path.getsize(sheet), 20_000)

        # The same command again: nothing runs; the stopped runs are not retried.
        again = self.scan(*grid)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        self.assertIn("all 2 runs are done already", again.stdout)
        self.assertIn("2 run(s) stopped on a simulation error before and are not retried", again.stdout)
        self.assertEqual([attempts(self.out, n) for n in names], [1, 1, 1, 1])
        self.assertEqual(self.table(), rows)

        # A new point and a later end time for an old one, into the same directory.
        more = self.scan("--variants", "tiny", "--ell0", "2", "--mu", "0.1,0.8", "--t-end", "6")
        self.assertEqual(more.returncode, 0, more.stdout + more.stderr)
        rows = self.table()
        self.assertEqual(len(rows), 5)
        # scan.md names every invocation that ran the grid, oldest first, not only the last.
        with open(os.path.join(self.out, "scan.md"), encoding="utf-8") as f:
            md = f.read()
        made = re.findall(r"^- \d{4}-\d\d-\d\d \d\d:\d\d UTC: `analysis/scan .*$", md, re.MULTILINE)
        self.assertEqual(len(made), 3, md[:2000])
        self.assertIn("--variants tiny,tiny-fail --ell0 2,4 --mu 0.1 --t-end 4 ", made[0])
        self.assertIn("it ran 4 run(s)", made[0])
        self.assertIn("it ran 0 run(s)", made[1])
        self.assertIn("--mu 0.1,0.8 --t-end 6 ", made[2])
        self.assertEqual((rows["tiny-l2-mu0.8-s1"]["status"], rows["tiny-l2-mu0.8-s1"]["t_reached"]),
                         ("done", "6"))
        self.assertEqual((rows["tiny-l2-mu0.1-s1"]["t_end"], rows["tiny-l2-mu0.1-s1"]["t_reached"]),
                         ("6", "6"))
        self.assertEqual(attempts(self.out, "tiny-l2-mu0.1-s1"), 2)  # continued, not redone
        self.assertEqual(rows["tiny-l4-mu0.1-s1"]["t_end"], "4")
        self.assertEqual(picture.png_size(sheet), scan_pictures.contact_sheet_size(4, 2))

        # The variant changed since: its old run names are refused, nothing runs.
        self.write_variant("tiny", kTiny.format(n0=5))
        changed = self.scan("--variants", "tiny", "--ell0", "2", "--mu", "0.1", "--t-end", "6")
        self.assertNotEqual(changed.returncode, 0)
        self.assertIn("tiny-l2-mu0.1-s1: N0: 4 then, 5 now", changed.stderr)
        self.write_variant("tiny", kTiny.format(n0=4))

        # The report alone, without rodd.
        os.remove(os.path.join(self.out, "scan.csv"))
        env = dict(os.environ, RODD="/nonexistent/rodd")
        report = self.scan("--report-only", rodd=False, env=env)
        self.assertEqual(report.returncode, 0, report.stdout + report.stderr)
        self.assertEqual(self.table(), rows)

        # --retry-failed starts a stopped run again from t = 0 (it stops again, the same way).
        retry = self.scan("--variants", "tiny-fail", "--ell0", "2", "--mu", "0.1", "--t-end", "4",
                          "--retry-failed")
        self.assertEqual(retry.returncode, 0, retry.stdout + retry.stderr)
        self.assertTrue(os.path.isdir(os.path.join(self.out, "retired", "tiny-fail-l2-mu0.1-s1.1")))
        self.assertEqual(attempts(self.out, "tiny-fail-l2-mu0.1-s1"), 1)
        self.assertEqual(self.table()["tiny-fail-l2-mu0.1-s1"]["message"],
                         rows["tiny-fail-l2-mu0.1-s1"]["message"])

    def test_clear_errors(self):
        unknown = self.scan("--variants", "tiny,nope", "--t-end", "4")
        self.assertNotEqual(unknown.returncode, 0)
        self.assertIn("unknown variant 'nope'", unknown.stderr)
        self.assertIn("available: tiny, tiny-fail", unknown.stderr)
        bad = self.scan("--variants", "tiny", "--mu", "0.1,fast")
        self.assertIn("--mu: 'fast' is not a number", bad.stderr)
        missing = self.scan("--variants", "tiny", "--rodd", "/nonexistent/rodd", rodd=False)
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("rodd not found at /nonexistent/rodd", missing.stderr)
        self.assertIn("build it", missing.stderr)
        self.write_variant("typo", "k_nn = 3\n")
        typo = self.scan("--variants", "typo", "--t-end", "4")
        self.assertNotEqual(typo.returncode, 0)
        self.assertIn("variant typo", typo.stderr)
        self.assertIn("unknown parameter 'k_nn'", typo.stderr)
        self.write_variant("range", "k_n = -5\n")   # rodd's own check of the config
        out_of_range = self.scan("--variants", "range", "--t-end", "4")
        self.assertNotEqual(out_of_range.returncode, 0)
        self.assertIn("variant range (run range-l", out_of_range.stderr)
        self.assertIn("'k_n' = -5 is out of range", out_of_range.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "runs")))
        nothing = self.scan("--report-only", rodd=False)
        self.assertIn("holds no scan", nothing.stderr)

    def test_the_repository_variants_are_valid_configs(self):
        directory = os.path.join(kRepo, "analysis", "variants")
        names = scan.available_variants(directory)
        self.assertIn("default", names)
        self.assertIn("old", names)
        defaults = scan.engine_defaults(kRodd)
        variants = {n: scan.load_variant(n, directory) for n in names}
        runs = scan.expand(scan.Grid(tuple(names), None, (0.45,), (1,), 150.0), variants, defaults)
        for run in runs:
            scan.check_config(kRodd, scan.write_config(self.tmp.name, run), run)
        # The old model pins every physics default of the engine it was written against.
        old = variants["old"].params
        self.assertEqual(variants["default"].params, {})
        for key in ("k_n", "gamma_n", "nu_cw", "dt", "max_overlap", "Lx", "Lz", "N0"):
            self.assertIn(key, old)


if __name__ == "__main__":
    unittest.main()
