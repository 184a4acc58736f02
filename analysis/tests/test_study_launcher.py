"""The study's launcher against a stand-in rodd: done markers, resuming, failures, rodd lookup."""

import os
import stat
import tempfile
import unittest
from unittest import mock

from rods_analysis import launcher, study

# A stand-in for rodd with the batch contract the launcher relies on: it appends its command
# line to <data-dir>/attempts; a config whose name contains "fail" exits 70 with a message on
# stderr; one containing "stop" exits 0 without a state hash the first time (as after SIGTERM)
# and finishes the next time; otherwise it prints state_hash= and exits 0.
kFakeRodd = """#!/usr/bin/python3
import os, sys
args = sys.argv[1:]
opt = lambda k: args[args.index(k) + 1]
d = opt("--data-dir")
os.makedirs(d, exist_ok=True)
with open(os.path.join(d, "attempts"), "a") as f:
    f.write(" ".join(args) + "\\n")
config = os.path.basename(opt("--config"))
if "fail" in config:
    print("error: invalid parameters: mu = -1 is out of range [0, 10000]", file=sys.stderr)
    sys.exit(70)
if "stop" in config and not os.path.exists(os.path.join(d, "stopped-once")):
    open(os.path.join(d, "stopped-once"), "w").close()
    print("SIGTERM at step 10: writing a checkpoint, then exiting", file=sys.stderr)
    sys.exit(0)
print("state_hash=0123456789abcdef")
"""


def spec(name, until=10.0, changes=()):
    params = {"Lx": 10, "Lz": 10, "ell0": 4, "a": 1, "mu": 0.1, "seed": 1}
    return study.RunSpec(name, "scan", params, until, 1.0, tuple(changes))


class LauncherTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = self.tmp.name
        self.rodd = os.path.join(self.out, "fake-rodd")
        with open(self.rodd, "w") as f:
            f.write(kFakeRodd)
        os.chmod(self.rodd, stat.S_IRWXU)
        self.specs = [spec("a"), spec("b", changes=[study.Change(5.0, "mu", 0.15)]), spec("c_stop"),
                      spec("d_fail")]
        study.write_runs(self.specs, study.SCALES["ci"], self.out)
        self.messages = []

    def tearDown(self):
        self.tmp.cleanup()

    def attempts(self, name):
        path = os.path.join(self.out, "runs", name, "attempts")
        if not os.path.exists(path):
            return []
        with open(path) as f:
            return f.read().splitlines()

    def launch(self):
        return launcher.Launcher(self.rodd, self.out, 5.0, jobs=2, log=self.messages.append).run(self.specs)

    def test_runs_are_marked_done_and_never_redone(self):
        first = {o.spec.name: o.status for o in self.launch()}
        self.assertEqual(first, {"a": "done", "b": "done", "c_stop": "stopped", "d_fail": "failed"})
        with open(os.path.join(self.out, "runs", "a", "done")) as f:
            self.assertEqual(f.readline().strip(), "state_hash=0123456789abcdef")
        self.assertFalse(os.path.exists(os.path.join(self.out, "runs", "c_stop", "done")))
        # The command line: resumable, checkpointing, the schedule as --set options.
        (cmd,) = self.attempts("b")
        for piece in ("--batch", "--until 10", "--restart auto", "--autosave-every 5",
                      "--set 5:mu=0.15", "--threads 1",
                      f"--data-dir {os.path.join(self.out, 'runs', 'b')}"):
            self.assertIn(piece, cmd)

        second = {o.spec.name: o.status for o in self.launch()}
        self.assertEqual(second, {"a": "skipped", "b": "skipped", "c_stop": "done", "d_fail": "failed"})
        self.assertEqual(len(self.attempts("a")), 1)
        self.assertEqual(len(self.attempts("c_stop")), 2)

    def test_a_done_run_asked_to_go_further_is_continued(self):
        self.launch()
        self.assertEqual(launcher.done_until(self.out, self.specs[0]), 10.0)
        longer = spec("a", until=15.0)
        self.assertFalse(launcher.is_done(self.out, longer))
        self.assertTrue(launcher.is_done(self.out, spec("a", until=8.0)))
        runner = launcher.Launcher(self.rodd, self.out, 5.0, jobs=1, log=self.messages.append,
                                   threads=3)
        (o,) = runner.run([longer])
        self.assertEqual(o.status, "done")
        self.assertEqual(launcher.done_until(self.out, longer), 15.0)
        first, second = self.attempts("a")
        self.assertIn("--until 10", first)
        self.assertIn("--until 15", second)
        self.assertIn("--threads 3", second)
        self.assertIsNone(launcher.done_until(self.out, spec("never_run")))

    def test_progress_lines_carry_elapsed_time_and_eta(self):
        self.launch()
        starts = [m for m in self.messages if m.startswith("  start ")]
        ends = [m for m in self.messages if m.startswith("  done ")]
        self.assertEqual(len(starts), 4)
        for line in starts + ends:
            self.assertRegex(line, r"\d+ s elapsed, ETA (\d+ (s|min)|[0-9.]+ h|now)\]")
        self.assertEqual(launcher.format_duration(42), "42 s")
        self.assertEqual(launcher.format_duration(720), "12 min")
        self.assertEqual(launcher.format_duration(3 * 3600), "3.0 h")

    def test_a_failure_reports_the_log(self):
        outcomes = {o.spec.name: o for o in self.launch()}
        fail = outcomes["d_fail"]
        self.assertEqual(fail.exit_code, 70)
        self.assertIn("mu = -1 is out of range", fail.message)
        self.assertTrue(any("failed d_fail" in m for m in self.messages))


class FindRoddTest(unittest.TestCase):
    def test_precedence_and_message(self):
        with tempfile.TemporaryDirectory() as d:
            exe = os.path.join(d, "rodd")
            with open(exe, "w") as f:
                f.write("#!/bin/sh\n")
            os.chmod(exe, stat.S_IRWXU)
            os.makedirs(os.path.join(d, "repo", "build", "bin"))
            repo_rodd = os.path.join(d, "repo", "build", "bin", "rodd")
            os.symlink(exe, repo_rodd)
            with mock.patch.dict(os.environ, {"RODD": exe}):
                self.assertEqual(launcher.find_rodd(None, "/nonexistent"), exe)
                with self.assertRaisesRegex(launcher.LaunchError, "--rodd"):
                    launcher.find_rodd(os.path.join(d, "missing"), "/nonexistent")
            with mock.patch.dict(os.environ, {}, clear=True):
                self.assertEqual(launcher.find_rodd(None, os.path.join(d, "repo")), repo_rodd)
                with self.assertRaisesRegex(launcher.LaunchError, "RODD=PATH"):
                    launcher.find_rodd(None, "/nonexistent")


if __name__ == "__main__":
    unittest.main()
