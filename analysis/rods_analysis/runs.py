"""A recorded run directory as the arrays the study uses.

``load_run(dir)`` reads the record that ``rodd --data-dir dir`` writes (engine/RECORDING.md)
through the team's reader (``reader.open_run``: segments stitched into one run, superseded rows
of a killed process dropped) and returns a ``Run`` holding the observables of MODEL.md §8 as one
series per name, the local stress grid and the velocity profile, in memory, with the files
closed. The rest of the study sees only ``Run``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from . import reader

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


def load_run(path: str) -> Run:
    """Read every segment of the run in ``path`` into one ``Run``; RunError if it cannot."""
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
