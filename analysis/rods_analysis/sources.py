"""Where the study's finished runs are: for ``reproduce --from-runs DIR``.

Two producers write runs of a study written by ``reproduce --write-runs DIR`` (runs.txt,
study.json, configs/):

- ``reproduce`` itself (``launcher``): run ``name`` in ``DIR/runs/<name>/``, finished when
  ``DIR/runs/<name>/done`` exists;
- a Slurm sweep (``deploy/slurm/rods-sweep submit DIR/runs.txt --out OUT``): run ``name`` in
  ``OUT/runs/<name>/data/``, finished when ``OUT/runs/<name>/state_hash`` exists; ``rods-sweep
  gather`` also lists the runs in ``OUT/gathered.json`` with their status, verified against the
  final checkpoint, and the runs file they came from.

``finished_runs(DIR)`` accepts either the study directory (with runs made by either producer
under it, i.e. ``--out`` = the study directory) or a sweep's OUT (found through gathered.json).
"""

from __future__ import annotations

import json
import os
from typing import Dict, List, Tuple

from . import study
from .launcher import kDoneMarker

kGathered = "gathered.json"
kSweep = "sweep.json"
kSweepDone = "state_hash"
kSweepData = "data"
# gathered.json statuses whose data the analysis uses: "done-unverified" means the run reached
# `until` but its final checkpoint could not be checked (reported, still analysed).
kUsable = ("done", "done-unverified")


class SourceError(RuntimeError):
    """DIR holds no study the analysis can read; the message says what it expected."""


def _local(directory: str, specs: List[study.RunSpec]) -> Dict[str, str]:
    found = {}
    for spec in specs:
        d = os.path.join(directory, study.kRunDir, spec.name)
        if os.path.isfile(os.path.join(d, kDoneMarker)):
            found[spec.name] = d
        elif os.path.isfile(os.path.join(d, kSweepDone)):
            found[spec.name] = os.path.join(d, kSweepData)
    return found


def _gathered(path: str) -> Tuple[str, Dict[str, str], List[str]]:
    """(study directory, name → data dir of usable runs, notes) from a gathered.json."""
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    runs_file = doc.get("runs_file")
    if not runs_file:
        raise SourceError(f"{path} names no runs_file")
    found, notes = {}, []
    for r in doc.get("runs", []):
        if r.get("status") in kUsable:
            found[r["name"]] = r["data_dir"]
        if r.get("problems"):
            notes.append(f"{r['name']}: {'; '.join(r['problems'])}")
    return os.path.dirname(os.path.abspath(runs_file)), found, notes


def finished_runs(directory: str):
    """(scale, specs, name → data directory of each finished run, notes)."""
    directory = os.path.abspath(directory)
    gathered = os.path.join(directory, kGathered)
    if os.path.isfile(os.path.join(directory, study.kStudyFile)):
        scale, specs = study.read_study(directory)
        found = _local(directory, specs)
        notes = []
        if os.path.isfile(gathered):
            _, from_sweep, notes = _gathered(gathered)
            found = {**from_sweep, **found}
        return scale, specs, found, notes
    if os.path.isfile(gathered):
        study_dir, found, notes = _gathered(gathered)
        if not os.path.isfile(os.path.join(study_dir, study.kStudyFile)):
            raise SourceError(
                f"{gathered} comes from {study_dir}, which holds no {study.kStudyFile}: submit a "
                "runs.txt written by 'analysis/reproduce --write-runs DIR'"
            )
        scale, specs = study.read_study(study_dir)
        return scale, specs, found, notes
    if os.path.isfile(os.path.join(directory, kSweep)):
        raise SourceError(
            f"{directory} is a rods-sweep output without {kGathered}: run "
            f"'deploy/slurm/rods-sweep gather {directory}' first"
        )
    raise SourceError(
        f"{directory} holds neither {study.kStudyFile} (written by 'analysis/reproduce "
        f"--write-runs DIR') nor a sweep's {kGathered}"
    )
