"""The Python side installs as one package with console commands, and a Python without numpy
gets a one-line hint instead of a traceback (issue 14 item 30)."""

import os
import subprocess
import sys
import tempfile
import tomllib
import unittest

kAnalysis = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
kCommands = ("rods-read", "rods-render", "rods-export-vtk", "rods-client")


class PackageTest(unittest.TestCase):
    def test_pyproject_declares_the_commands(self):
        with open(os.path.join(kAnalysis, "pyproject.toml"), "rb") as f:
            project = tomllib.load(f)
        self.assertEqual(sorted(project["project"]["scripts"]), sorted(kCommands))

    def test_installs_into_a_venv_and_the_commands_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            venv = os.path.join(tmp, "venv")
            subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], check=True, timeout=120)
            pip = subprocess.run([os.path.join(venv, "bin", "pip"), "install", "--no-build-isolation", "--no-index",
                                  "--no-cache-dir", "-e", kAnalysis], capture_output=True, text=True, timeout=300)
            self.assertEqual(pip.returncode, 0, pip.stdout + pip.stderr)
            for command in kCommands:
                r = subprocess.run([os.path.join(venv, "bin", command), "--help"], capture_output=True, text=True,
                                   timeout=60, cwd=tmp)
                self.assertEqual(r.returncode, 0, f"{command}: {r.stderr}")
                self.assertIn("usage:", r.stdout)
            r = subprocess.run([os.path.join(venv, "bin", "rods-read"), os.path.join(tmp, "none")],
                               capture_output=True, text=True, timeout=60)
            self.assertEqual(r.returncode, 1)
            self.assertIn("no HDF5 record", r.stderr)

    def test_a_python_without_numpy_gets_a_hint(self):
        # -S: no site packages, so no numpy: what a plain python3 (pyenv, a bare venv) looks like.
        for script in ("render.py", "export_vtk.py", "reproduce", "scan"):
            r = subprocess.run([sys.executable, "-S", os.path.join(kAnalysis, script), "run"],
                               capture_output=True, text=True, timeout=60)
            self.assertEqual(r.returncode, 1, f"{script}: {r.stderr}")
            self.assertNotIn("Traceback", r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn("has no numpy; run it with /usr/bin/python3", r.stderr)


if __name__ == "__main__":
    unittest.main()
