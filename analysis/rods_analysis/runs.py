"""A recorded run directory as numpy arrays: the study's adapter to the HDF5 record.

``load_run(dir)`` opens the segment files ``run-<k>.h5`` that ``rodd --data-dir dir`` writes
(engine/rods/recorder.hpp: H5MD 1.1, one segment per start or restart) and returns a ``Run``
with the observables of MODEL.md §8 as one series per name, the local stress grid and the
velocity profile. This module is the only place in the study that knows the file layout; it
uses the team's reader (``rods_analysis.reader``) when it is there and reads the files itself
otherwise (the same rules), so the rest of the study sees the same ``Run`` either way.

Segments are joined as the recorder documents: segment k holds rows with step > its
start_step; rows of segment k with a step beyond the start step of any later segment were
written after the checkpoint that later segment resumed from, by the process that was killed,
and are superseded.
"""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

# The observables every study analysis needs; a run missing one is reported by name.
kRequired = ("Q", "mu", "n_rods", "sigma_love_xx", "sigma_love_zz", "n_columns")


@dataclass(frozen=True)
class Grid:
    """The local paper stress per cell (MODEL.md §8 "Local field").

    t: (T,) sample times; x: (nx,) and z: (nz,) cell centres [d];
    xx, zz, xz: (T, nz, nx) paper stress [mass/time^2] (Love–Weber is twice it).
    """

    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    xx: np.ndarray
    zz: np.ndarray
    xz: np.ndarray


@dataclass(frozen=True)
class Profile:
    """Velocity profile in z bins: t (T,), z (bins,), vz, vx, count (T, bins)."""

    t: np.ndarray
    z: np.ndarray
    vz: np.ndarray
    vx: np.ndarray
    count: np.ndarray


@dataclass(frozen=True)
class Run:
    """One run: parameters at its start, observables sampled every Δt_s, fields.

    t:      (T,) sample times of the observables [time].
    series: name → (T,) values (``Q``, ``mu``, ``sigma_love_xx``, ``n_columns``, ...).
    params: parameter name → value at the run's start (live changes show in ``series['mu']``).
    grid, profile: None when the run recorded none (field_interval = 0).
    """

    path: str
    params: Dict[str, object]
    t: np.ndarray
    series: Dict[str, np.ndarray]
    grid: Optional[Grid] = None
    profile: Optional[Profile] = None
    segments: List[str] = field(default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.series[name]
        except KeyError:
            raise KeyError(
                f"run {self.path}: no observable {name!r}; it has {sorted(self.series)}"
            ) from None

    @property
    def t_end(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0


class RunError(RuntimeError):
    """A run directory that cannot be read: the message names the directory and the reason."""


def segment_files(path: str) -> List[str]:
    """The segment files of a run directory, in segment order."""
    return sorted(glob.glob(os.path.join(path, "run-[0-9][0-9][0-9][0-9].h5")))


def _open(h5py, path: str):
    # A file still being written (a live run, or one left by a killed writer) opens only in
    # SWMR mode; a completed one opens either way.
    try:
        return h5py.File(path, "r", swmr=True)
    except OSError:
        return h5py.File(path, "r")


def _decode(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read_segment(h5py, path: str):
    with _open(h5py, path) as f:
        start_step = int(f["segment"].attrs.get("start_step", 0)) if "segment" in f else 0
        params = {}
        if "parameters" in f:
            for name, ds in f["parameters"].items():
                params[name] = _decode(ds[()])
        obs = f["observables"]
        steps = obs["Q/step"][:] if "Q" in obs else np.empty(0, dtype=np.int64)
        times = obs["Q/time"][:] if "Q" in obs else np.empty(0)
        series = {}
        for name, group in obs.items():
            if not hasattr(group, "keys") or "value" not in group:
                continue
            value = group["value"]
            if value.ndim == 1 and value.shape[0] == steps.shape[0]:
                series[name] = value[:]
        fields = {}
        for name in ("stress_grid_xx", "stress_grid_zz", "stress_grid_xz"):
            if name in obs and obs[name]["value"].shape[0] > 0:
                fields[name] = obs[name]["value"][:]
        if fields:
            fields["step"] = obs["stress_grid_xx/step"][:]
            fields["time"] = obs["stress_grid_xx/time"][:]
            fields["x"] = obs["stress_grid_x"][:]
            fields["z"] = obs["stress_grid_z"][:]
        prof = {}
        if "velocity_profile_vz" in obs and obs["velocity_profile_vz/value"].shape[0] > 0:
            for name in ("vz", "vx", "count"):
                prof[name] = obs[f"velocity_profile_{name}/value"][:]
            prof["step"] = obs["velocity_profile_vz/step"][:]
            prof["time"] = obs["velocity_profile_vz/time"][:]
            prof["z"] = obs["velocity_profile_z"][:]
    return start_step, params, steps, times, series, fields, prof


def _keep_masks(starts: List[int], steps_per_segment: List[np.ndarray]) -> List[np.ndarray]:
    """Rows of segment k that survive: step ≤ the start step of every later segment."""
    masks = []
    for k, steps in enumerate(steps_per_segment):
        later = starts[k + 1 :]
        bound = min(later) if later else np.iinfo(np.int64).max
        masks.append(steps <= bound)
    return masks


def load_run(path: str) -> Run:
    """Read every segment of the run in ``path`` and join them into one ``Run``."""
    try:
        from . import reader  # the team's reader (analysis/rods_analysis/reader.py)
    except ImportError:
        reader = None
    if reader is not None and hasattr(reader, "open_run"):
        return _from_reader(reader, path)
    return _load_h5(path)


def _load_h5(path: str) -> Run:
    try:
        import h5py
    except ImportError as err:  # pragma: no cover - Debian's python3-h5py is a dependency
        raise RunError(
            f"run {path}: h5py is missing; run the study with /usr/bin/python3 ({err})"
        ) from None
    files = segment_files(path)
    if not files:
        raise RunError(
            f"run {path}: no run-<k>.h5 segment files (was rodd given --data-dir {path}, and "
            "was it built with the recorder?)"
        )
    segs = []
    for f in files:
        try:
            segs.append(_read_segment(h5py, f))
        except (OSError, KeyError) as err:
            raise RunError(f"run {path}: cannot read segment {f}: {err}") from None
    starts = [s[0] for s in segs]
    masks = _keep_masks(starts, [s[2] for s in segs])
    names = set(segs[0][4])
    for s in segs[1:]:
        names &= set(s[4])
    series = {
        n: np.concatenate([s[4][n][m] for s, m in zip(segs, masks)]) for n in sorted(names)
    }
    t = np.concatenate([s[3][m] for s, m in zip(segs, masks)])
    missing = [n for n in kRequired if n not in series]
    if missing:
        raise RunError(f"run {path}: the record lacks the observables {missing}")

    grid = None
    fields = [s[5] for s in segs]
    if all(fields):
        fmasks = _keep_masks(starts, [f["step"] for f in fields])
        cat = lambda key: np.concatenate([f[key][m] for f, m in zip(fields, fmasks)])  # noqa: E731
        grid = Grid(
            t=cat("time"),
            x=fields[0]["x"],
            z=fields[0]["z"],
            xx=cat("stress_grid_xx"),
            zz=cat("stress_grid_zz"),
            xz=cat("stress_grid_xz"),
        )
    profile = None
    profs = [s[6] for s in segs]
    if all(profs):
        pmasks = _keep_masks(starts, [p["step"] for p in profs])
        cat = lambda key: np.concatenate([p[key][m] for p, m in zip(profs, pmasks)])  # noqa: E731
        profile = Profile(cat("time"), profs[0]["z"], cat("vz"), cat("vx"), cat("count"))
    return Run(path, segs[0][1], t, series, grid, profile, files)


def _from_reader(reader, path: str) -> Run:
    """The same ``Run`` through the team's reader (``reader.open_run``)."""
    try:
        with reader.open_run(path) as r:
            params = r.parameters(0)
            names = r.observable_names()
            missing = [n for n in kRequired if n not in names]
            if missing:
                raise RunError(f"run {path}: the record lacks the observables {missing}")
            q = r.observable("Q")
            series = {}
            for name in names:
                s = r.observable(name)
                if s.value.ndim == 1 and len(s) == len(q):
                    series[name] = s.value
            grid = None
            if "stress_grid_xx" in names:
                xx, zz, xz = (r.observable(f"stress_grid_{c}") for c in ("xx", "zz", "xz"))
                n = min(len(xx), len(zz), len(xz))
                if n:
                    grid = Grid(xx.time[:n], r.static("stress_grid_x"), r.static("stress_grid_z"),
                                xx.value[:n], zz.value[:n], xz.value[:n])
            profile = None
            if "velocity_profile_vz" in names:
                vz, vx, count = (r.observable(f"velocity_profile_{c}") for c in ("vz", "vx", "count"))
                n = min(len(vz), len(vx), len(count))
                if n:
                    profile = Profile(vz.time[:n], r.static("velocity_profile_z"), vz.value[:n],
                                      vx.value[:n], count.value[:n])
            segments = [seg.path for seg in r.segments]
    except reader.RecordError as err:
        raise RunError(f"run {path}: {err}") from None
    return Run(path, params, q.time, series, grid, profile, segments)
