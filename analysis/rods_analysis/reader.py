"""Read the HDF5 record of a run (``rodd --data-dir D``) as one run.

A run directory holds one H5MD 1.1 file per segment, ``run-0000.h5``, ``run-0001.h5``, …: a new
segment starts at each (re)start. A segment started from a state at step S holds rows with
step > S; when a later segment starts from S' (a restart from a checkpoint at S'), rows of the
earlier segments with step > S' were written by the process that was killed after that
checkpoint and are superseded. This module stitches the segments: each segment contributes its
rows with step ≤ the start step of every later segment, so the result has no duplicated and no
missing sample.

Files are opened in SWMR read mode, so a run can be read while ``rodd`` writes it and a segment
left by a killed writer opens as it is; ``Run.refresh()`` picks up rows written since.

    from rods_analysis import reader
    with reader.open_run("runs/h1") as run:
        print(run.summary())
        q = run.observable("Q")                 # Series: step, time, value, unit
        for frame in run.snapshots():           # Frame: live rods only, N per frame
            print(frame.time, frame.n, frame.position.shape)
        grid = run.observable("stress_grid_xx")  # value (T, nz, nx)
        lineage = run.lineage()                  # dict of arrays, fates as names

Needs h5py and numpy (Debian's ``/usr/bin/python3``).
"""

from __future__ import annotations

import dataclasses
import glob
import os
import re
from typing import Dict, Iterator, List, Optional

import h5py
import numpy as np

SEGMENT_PATTERN = re.compile(r"^run-(\d+)\.h5$")

# Per-rod datasets of a snapshot, besides id: name -> how many values per rod.
ROD_FIELDS = (
    "parent_id",
    "position",
    "orientation",
    "velocity",
    "length",
    "angular_velocity",
    "growth_rate",
    "division_length",
    "birth_time",
    "virial",
)

FATES = {1: "divided", 2: "exited_low", 3: "exited_high"}


class RecordError(Exception):
    """A run directory or segment that cannot be read, with the reason."""


@dataclasses.dataclass(frozen=True)
class Series:
    """A time series: ``value[k]`` was taken at ``step[k]`` and ``time[k]``."""

    name: str
    step: np.ndarray
    time: np.ndarray
    value: np.ndarray
    unit: str

    def __len__(self) -> int:
        return int(self.step.size)


@dataclasses.dataclass(frozen=True)
class Frame:
    """One snapshot with its live rods only (ascending id); arrays have N rows."""

    index: int
    step: int
    time: float
    id: np.ndarray                 # (N,) int64
    parent_id: np.ndarray          # (N,) int64, -1 for the initial rods
    position: np.ndarray           # (N, 2) centre (x, z) [d]
    orientation: np.ndarray        # (N, 2) unit axis u = (cos θ, sin θ) in (x, z)
    velocity: np.ndarray           # (N, 2) [d/time]
    length: np.ndarray             # (N,) [d]
    angular_velocity: np.ndarray   # (N,) [rad/time]
    growth_rate: np.ndarray        # (N,) [1/time]
    division_length: np.ndarray    # (N,) [d]
    birth_time: np.ndarray         # (N,) [time]
    virial: np.ndarray             # (N, 2, 2) W[a][b] = Σ_c r_a F_b [mass d²/time²]

    @property
    def n(self) -> int:
        return int(self.id.size)

    @property
    def theta(self) -> np.ndarray:
        """Axis angle from +x towards +z [rad], in (−π, π]."""
        return np.arctan2(self.orientation[:, 1], self.orientation[:, 0])


@dataclasses.dataclass
class Segment:
    """One file of the run and the rows of it that belong to the run."""

    path: str
    index: int
    start_step: int
    start_time: float
    restart_from: str
    file: h5py.File
    # Rows with step <= keep_until belong to the run (None: all of them).
    keep_until: Optional[int] = None

    def kept(self, steps: np.ndarray) -> np.ndarray:
        """Boolean mask of the rows of this segment that belong to the run."""
        ok = (steps > self.start_step) & (steps >= 0)
        if self.keep_until is not None:
            ok &= steps <= self.keep_until
        return ok


def segment_paths(directory: str) -> List[str]:
    """The segment files of a run directory, in segment order."""
    found = []
    for path in glob.glob(os.path.join(directory, "run-*.h5")):
        m = SEGMENT_PATTERN.match(os.path.basename(path))
        if m:
            found.append((int(m.group(1)), path))
    return [p for _, p in sorted(found)]


def _open_h5(path: str) -> h5py.File:
    """Opens a segment for reading: SWMR first (works while rodd writes it, and for a file a
    killed writer left marked open), then a plain open (files not written in SWMR mode)."""
    try:
        return h5py.File(path, "r", libver="latest", swmr=True)
    except OSError as swmr_error:
        try:
            return h5py.File(path, "r")
        except OSError:
            raise RecordError(f"cannot open segment '{path}': {swmr_error}") from swmr_error


def _text(value) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _text(value[()])
    return str(value)


def _rows(*datasets: h5py.Dataset) -> int:
    """Rows complete in every dataset of a family (while a file grows, or after a kill, the
    datasets of one element may differ in length by a block)."""
    return min(int(d.shape[0]) for d in datasets)


class Run:
    """A run directory read as one run. Use ``open_run``; close it (or use ``with``)."""

    def __init__(self, directory: str):
        self.directory = directory
        paths = segment_paths(directory)
        if not paths:
            raise RecordError(
                f"no HDF5 record in '{directory}': expected run-0000.h5, … written by "
                "rodd --data-dir")
        self.segments: List[Segment] = []
        try:
            for path in paths:
                f = _open_h5(path)
                seg = f.get("segment")
                if seg is None:
                    f.close()
                    raise RecordError(f"'{path}' is not a rods record (no /segment group)")
                self.segments.append(Segment(
                    path=path,
                    index=int(seg.attrs["index"]),
                    start_step=int(seg.attrs["start_step"]),
                    start_time=float(seg.attrs["start_time"]),
                    restart_from=_text(seg.attrs.get("restart_from", "")),
                    file=f))
        except Exception:
            self.close()
            raise
        # A segment's rows belong to the run up to the start of every later segment.
        later_min = None
        for seg in reversed(self.segments):
            seg.keep_until = later_min
            later_min = seg.start_step if later_min is None else min(later_min, seg.start_step)

    # ---- Life cycle -----------------------------------------------------------------------

    def close(self) -> None:
        for seg in self.segments:
            try:
                seg.file.close()
            except Exception:  # noqa: BLE001 - closing is best effort
                pass
        self.segments = []

    def __enter__(self) -> "Run":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def refresh(self) -> None:
        """Sees rows written since the files were opened (a run being written)."""
        for seg in self.segments:
            for name, obj in _datasets(seg.file):
                if obj.shape and obj.maxshape[0] is None:
                    obj.refresh()

    # ---- What the run holds -----------------------------------------------------------------

    def observable_names(self) -> List[str]:
        """Time-dependent observables (each with step, time, value)."""
        names: Dict[str, None] = {}
        for seg in self.segments:
            obs = seg.file.get("observables")
            if obs is None:
                continue
            for name, obj in obs.items():
                if isinstance(obj, h5py.Group) and "value" in obj:
                    names[name] = None
        return list(names)

    def static_names(self) -> List[str]:
        """Time-independent observables (grid cell and profile bin centres)."""
        obs = self.segments[0].file.get("observables")
        return [n for n, o in obs.items() if isinstance(o, h5py.Dataset)] if obs else []

    def summary(self) -> str:
        """A human-readable listing: segments, observables with sample counts and units,
        snapshots, lineage and journal rows."""
        lines = [f"run {self.directory}: {len(self.segments)} segment(s)"]
        for seg in self.segments:
            keep = "all rows" if seg.keep_until is None else f"rows up to step {seg.keep_until}"
            src = f" from {seg.restart_from}" if seg.restart_from else ""
            lines.append(f"  {os.path.basename(seg.path)}: starts after step {seg.start_step} "
                         f"(t = {seg.start_time:g}){src}; {keep}")
        lines.append("observables:")
        for name in self.observable_names():
            s = self.observable(name)
            shape = "×".join(str(d) for d in s.value.shape[1:]) or "scalar"
            span = f"t = {s.time[0]:g} … {s.time[-1]:g}" if len(s) else "empty"
            lines.append(f"  {name:24s} {len(s):7d} samples  {shape:10s} [{s.unit}]  {span}")
        frames = self.snapshot_steps()
        lines.append(f"snapshots: {frames.size} (particles/rods)")
        lines.append(f"lineage: {self.lineage()['id'].size} rows; journal: "
                     f"{len(self.journal())} commands")
        return "\n".join(lines)

    def parameters(self, segment: int = 0) -> Dict[str, object]:
        """The parameters in force when a segment started (0: the run's start; -1: the latest
        restart), name -> value."""
        group = self.segments[segment].file["parameters"]
        out: Dict[str, object] = {}
        for name, ds in group.items():
            v = ds[()]
            if isinstance(v, bytes):
                v = v.decode()
            elif isinstance(v, np.generic):
                v = v.item()
            out[name] = v
        return out

    def config_toml(self, segment: int = 0) -> str:
        """The resolved configuration of a segment as TOML text."""
        return _text(self.segments[segment].file["parameters"].attrs["toml"])

    # ---- Time series ------------------------------------------------------------------------

    def observable(self, name: str) -> Series:
        """Any time-dependent observable of the whole run, segments stitched."""
        steps, times, values = [], [], []
        unit = None
        found = False
        for seg in self.segments:
            group = seg.file.get(f"observables/{name}")
            if group is None:
                continue
            found = True
            s, t, v = group["step"], group["time"], group["value"]
            unit = unit or _text(v.attrs.get("unit", ""))
            n = _rows(s, t, v)
            step = s[:n]
            keep = seg.kept(step)
            steps.append(step[keep])
            times.append(t[:n][keep])
            values.append(v[:n][keep])
        if not found:
            raise KeyError(f"no observable '{name}' in {self.directory}; it holds: "
                           + ", ".join(self.observable_names()))
        return Series(name, np.concatenate(steps), np.concatenate(times),
                      np.concatenate(values), unit or "")

    def static(self, name: str) -> np.ndarray:
        """A time-independent observable, e.g. ``stress_grid_z`` or ``velocity_profile_z``."""
        return self.segments[0].file[f"observables/{name}"][...]

    # ---- Snapshots ----------------------------------------------------------------------------

    def _frame_rows(self):
        """(segment, row) of every snapshot of the run, in order."""
        out = []
        for seg in self.segments:
            rods = seg.file.get("particles/rods")
            if rods is None:
                continue
            datasets = [rods["id/step"], rods["id/time"], rods["id/value"]]
            datasets += [rods[f"{f}/value"] for f in ROD_FIELDS]
            n = _rows(*datasets)
            steps = rods["id/step"][:n]
            for row in np.nonzero(seg.kept(steps))[0]:
                out.append((seg, int(row)))
        return out

    def snapshot_steps(self) -> np.ndarray:
        return np.array([seg.file["particles/rods/id/step"][row] for seg, row in self._frame_rows()],
                        dtype=np.int64)

    def snapshot_count(self) -> int:
        return len(self._frame_rows())

    def snapshot(self, index: int) -> Frame:
        """Snapshot `index` of the run (negative counts from the end)."""
        rows = self._frame_rows()
        if not rows:
            raise IndexError(f"{self.directory} holds no snapshots")
        seg, row = rows[index]
        return self._read_frame(seg, row, index % len(rows))

    def snapshots(self, start: int = 0, stop: Optional[int] = None, every: int = 1) -> Iterator[Frame]:
        """Iterates snapshots [start, stop) with the given stride, each with its own N."""
        rows = self._frame_rows()
        for k in range(*slice(start, stop, every).indices(len(rows))):
            seg, row = rows[k]
            yield self._read_frame(seg, row, k)

    @staticmethod
    def _read_frame(seg: Segment, row: int, index: int) -> Frame:
        rods = seg.file["particles/rods"]
        ids = rods["id/value"][row]
        live = ids >= 0
        n = int(np.count_nonzero(live))
        fields = {}
        for f in ROD_FIELDS:
            fields[f] = rods[f"{f}/value"][row, :ids.size][live][:n]
        return Frame(index=index, step=int(rods["id/step"][row]), time=float(rods["id/time"][row]),
                     id=ids[live], **fields)

    # ---- Lineage and journal --------------------------------------------------------------

    def lineage(self) -> Dict[str, np.ndarray]:
        """One row per rod that left: id, parent_id, birth_time, death_time, death_step, and
        fate ('divided', 'exited_low', 'exited_high'), in the order they left."""
        cols = ("id", "parent_id", "birth_time", "death_time", "death_step", "fate")
        parts = {c: [] for c in cols}
        for seg in self.segments:
            g = seg.file.get("lineage")
            if g is None:
                continue
            n = _rows(*(g[c] for c in cols))
            steps = g["death_step"][:n]
            keep = seg.kept(steps)
            for c in cols:
                parts[c].append(g[c][:n][keep])
        out = {c: (np.concatenate(parts[c]) if parts[c] else np.empty(0)) for c in cols}
        out["fate"] = np.array([FATES.get(int(v), "unknown") for v in out["fate"]], dtype=object)
        return out

    def journal(self) -> List[dict]:
        """The accepted commands: dicts with step, time and the command's JSON text."""
        out = []
        for seg in self.segments:
            g = seg.file.get("journal")
            if g is None:
                continue
            n = _rows(g["step"], g["time"], g["value"])
            steps = g["step"][:n]
            keep = seg.kept(steps)
            for s, t, v in zip(steps[keep], g["time"][:n][keep], g["value"][:n][keep]):
                out.append({"step": int(s), "time": float(t), "command": _text(v).rstrip("\0")})
        return out


def _datasets(group: h5py.Group):
    out = []
    group.visititems(lambda name, obj: out.append((name, obj)) if isinstance(obj, h5py.Dataset) else None)
    return out


def open_run(directory: str) -> Run:
    """Opens a run directory (or a directory holding one segment file)."""
    if os.path.isfile(directory):
        raise RecordError(f"'{directory}' is a file: pass the run directory (rodd --data-dir)")
    return Run(directory)
