"""End to end: ``analysis/reproduce --scale ci`` through the real rodd, then a resumed rerun and
``--from-runs``. Needs build/bin/rodd (or $RODD) built with the recorder; about 10 s of CPU."""

import os
import subprocess
import sys
import tempfile
import unittest

from rods_analysis import figures, study

kRepo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
kReproduce = os.path.join(kRepo, "analysis", "reproduce")
kRodd = os.environ.get("RODD") or os.path.join(kRepo, "build", "bin", "rodd")
kPngMagic = b"\x89PNG\r\n\x1a\n"


def reproduce(*args):
    return subprocess.run([sys.executable, kReproduce, *args], capture_output=True, text=True,
                          timeout=280)


@unittest.skipUnless(os.access(kRodd, os.X_OK),
                     f"no rodd at {kRodd}: build it (deploy/build.sh) to run the study end to end")
class ReproduceCiTest(unittest.TestCase):
    def check_outputs(self, out):
        for name in figures.FIGURES:
            path = os.path.join(out, name)
            self.assertTrue(os.path.isfile(path), f"{name} missing")
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), kPngMagic, name)
            self.assertGreater(os.path.getsize(path), 10_000, f"{name} looks empty")
        with open(os.path.join(out, "summary.md"), encoding="utf-8") as f:
            text = f.read()
        for section in ("## Scans", "## Hysteresis cycle", "## Long runs", "## Local pressures",
                        "## Pressure profile", "## Pearson correlations"):
            self.assertIn(section, text)
        self.assertNotIn("Missing runs", text)
        self.assertIn("±", text)
        with open(os.path.join(out, "pearson.csv"), encoding="utf-8") as f:
            rows = f.read().splitlines()
        # One row per stage of the cycle plus one per long run.
        scale = study.SCALES["ci"]
        self.assertEqual(len(rows), 1 + len(study.cycle_mu_values(scale)) + len(scale.long_mu))

    def test_reproduce_resume_and_from_runs(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "study")
            first = reproduce("--scale", "ci", "--out", out, "--rodd", kRodd)
            self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
            self.check_outputs(out)
            n_runs = len(study.protocol(study.SCALES["ci"]))
            for spec in study.protocol(study.SCALES["ci"]):
                self.assertTrue(os.path.isfile(os.path.join(out, "runs", spec.name, "done")), spec.name)

            again = reproduce("--scale", "ci", "--out", out, "--rodd", kRodd)
            self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
            self.assertIn(f"all {n_runs} runs are done already", again.stdout)

            other = os.path.join(d, "figures")
            elsewhere = reproduce("--from-runs", out, "--out", other)
            self.assertEqual(elsewhere.returncode, 0, elsewhere.stdout + elsewhere.stderr)
            self.check_outputs(other)

            wrong = reproduce("--scale", "quick", "--out", out, "--rodd", kRodd)
            self.assertNotEqual(wrong.returncode, 0)
            self.assertIn("ci-scale study", wrong.stderr)


if __name__ == "__main__":
    unittest.main()
