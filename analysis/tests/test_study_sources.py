"""Finding a study's finished runs (sources.finished_runs): reproduce's own layout and a Slurm
sweep's (deploy/slurm/README.md "Files of a sweep")."""

import json
import os
import tempfile
import unittest

from rods_analysis import sources, study


def touch(path, text=""):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


class FinishedRunsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = os.path.join(self.tmp.name, "study")
        self.scale = study.SCALES["ci"]
        self.specs = study.protocol(self.scale)
        self.runs_txt = study.write_runs(self.specs, self.scale, self.dir)
        self.names = [s.name for s in self.specs]

    def tearDown(self):
        self.tmp.cleanup()

    def test_reproduce_layout_and_sweep_layout_under_the_study(self):
        a, b, c = self.names[:3]
        touch(os.path.join(self.dir, "runs", a, "done"), "state_hash=1\n")
        touch(os.path.join(self.dir, "runs", b, "state_hash"), "2\n")  # rods-sweep --out DIR
        touch(os.path.join(self.dir, "runs", c, "rodd.log"))  # started, not finished
        scale, specs, found, notes = sources.finished_runs(self.dir)
        self.assertEqual(scale, self.scale)
        self.assertEqual(specs, self.specs)
        self.assertEqual(found, {a: os.path.join(self.dir, "runs", a),
                                 b: os.path.join(self.dir, "runs", b, "data")})
        self.assertEqual(notes, [])

    def test_sweep_out_elsewhere_through_gathered_json(self):
        out = os.path.join(self.tmp.name, "sweep")
        runs = [
            {"name": self.names[0], "status": "done", "data_dir": "/x/0/data", "problems": []},
            {"name": self.names[1], "status": "done-unverified", "data_dir": "/x/1/data",
             "problems": ["no valid final checkpoint: gone"]},
            {"name": self.names[2], "status": "failed", "data_dir": "/x/2/data",
             "problems": ["run is failed"]},
        ]
        touch(os.path.join(out, "gathered.json"),
              json.dumps({"format": "rods-sweep-gathered/1", "runs_file": self.runs_txt, "runs": runs}))
        scale, specs, found, notes = sources.finished_runs(out)
        self.assertEqual(scale.name, "ci")
        self.assertEqual(found, {self.names[0]: "/x/0/data", self.names[1]: "/x/1/data"})
        self.assertEqual(len(notes), 2)

    def test_messages_say_what_is_missing(self):
        out = os.path.join(self.tmp.name, "sweep")
        touch(os.path.join(out, "sweep.json"), "{}")
        with self.assertRaisesRegex(sources.SourceError, "rods-sweep gather"):
            sources.finished_runs(out)
        with self.assertRaisesRegex(sources.SourceError, "--write-runs"):
            sources.finished_runs(self.tmp.name)


if __name__ == "__main__":
    unittest.main()
