"""analysis/reproduce refuses what cannot work before it writes anything, and says how long the
study takes in words that mean something (issue 14 item 26)."""

import os
import subprocess
import sys
import tempfile
import unittest

from rods_analysis import study

kReproduce = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "reproduce")


class ReproduceCommandLineTest(unittest.TestCase):
    def test_zero_jobs_is_a_usage_error_that_writes_nothing(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "study")
            for jobs in ("0", "-3", "two"):
                p = subprocess.run([sys.executable, kReproduce, "--scale", "ci", "--jobs", jobs, "--out", out,
                                    "--rodd", "/bin/true"], capture_output=True, text=True, timeout=60)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn("--jobs", p.stderr)
                self.assertNotIn("Traceback", p.stderr)
                self.assertFalse(os.path.exists(out), f"--jobs {jobs} left {out} behind")

    def test_estimates_are_never_about_zero_minutes(self):
        self.assertEqual(study.duration_text(0.2), "about 1 s")
        self.assertEqual(study.duration_text(20), "about 20 s")
        self.assertEqual(study.duration_text(90), "about 2 min")
        self.assertEqual(study.duration_text(7200), "about 2.0 h")


if __name__ == "__main__":
    unittest.main()
