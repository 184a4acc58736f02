"""Pictures of a snapshot, like a microscope image of the channel.

Each rod is drawn as its capsule (a segment of half-length h swept by a disk of radius d/2),
coloured by its orientation with a circular colour map: the angle φ of the axis to the channel
axis z, in (−90°, 90°], where −90° and +90° are the same orientation and the same colour. The
channel is drawn with z horizontal (the open ends left and right, dashed) and x vertical (the
side walls, solid); the title gives the time, N and the nematic order Q.

    from rods_analysis import reader, picture
    with reader.open_run("D") as run:
        picture.render_snapshot(run, -1, "last.png")            # one picture
        picture.render_frames(run, "frames/", start=0)           # a movie's frames

Needs matplotlib (Debian's python3-matplotlib); the Agg backend, no display.
"""

from __future__ import annotations

import os
from typing import List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

# Cyclic, so that φ = −90° and φ = +90° (the same axis) get the same colour.
COLOR_MAP = "hsv"
BACKGROUND = "#15171a"
WALL_COLOR = "#c8c8c8"
ARC_POINTS = 11  # points per cap of a capsule outline (odd: the tip is one of them)


def capsule_outlines(position: np.ndarray, orientation: np.ndarray, half_length: np.ndarray,
                     radius: float = 0.5, arc_points: int = ARC_POINTS) -> np.ndarray:
    """Outline polygons of capsules, shape (N, 2 arc_points, 2) in (x, z).

    Cap centres are r ± h u; each cap is a half circle of the given radius, the two joined by
    the straight sides of the cylinder."""
    position = np.asarray(position, dtype=float).reshape(-1, 2)
    u = np.asarray(orientation, dtype=float).reshape(-1, 2)
    h = np.asarray(half_length, dtype=float).reshape(-1)
    theta = np.arctan2(u[:, 1], u[:, 0])
    # Around the +h cap from θ − 90° to θ + 90°, then the −h cap from θ + 90° to θ + 270°.
    arc = np.linspace(-0.5 * np.pi, 0.5 * np.pi, arc_points)
    a_plus = theta[:, None] + arc[None, :]
    a_minus = a_plus + np.pi
    plus = position[:, None, :] + h[:, None, None] * u[:, None, :]
    minus = position[:, None, :] - h[:, None, None] * u[:, None, :]
    ring_plus = plus + radius * np.stack([np.cos(a_plus), np.sin(a_plus)], axis=-1)
    ring_minus = minus + radius * np.stack([np.cos(a_minus), np.sin(a_minus)], axis=-1)
    return np.concatenate([ring_plus, ring_minus], axis=1)


def half_lengths(length: np.ndarray, length_includes_caps: bool = True) -> np.ndarray:
    """h from l (MODEL.md §1): (l − d)/2 tip to tip, l/2 when l is the cylinder length."""
    length = np.asarray(length, dtype=float)
    return np.maximum(0.0, 0.5 * (length - 1.0)) if length_includes_caps else 0.5 * length


def axis_angle_to_z(orientation: np.ndarray) -> np.ndarray:
    """φ, the angle of a (headless) axis to the z axis, in degrees in (−90, 90]."""
    u = np.asarray(orientation, dtype=float).reshape(-1, 2)
    phi = np.degrees(np.arctan2(u[:, 0], u[:, 1]))  # from +z towards +x
    phi = (phi + 90.0) % 180.0 - 90.0                # headless: mod 180°
    return np.where(phi == -90.0, 90.0, phi)


def rod_polygons(position, orientation, length, length_includes_caps: bool = True) -> np.ndarray:
    """Capsule outlines of rods drawn with z horizontal and x vertical: (N, 2 ARC_POINTS, 2) in
    (z, x), as the channel pictures draw them."""
    outlines = capsule_outlines(position, orientation, half_lengths(length, length_includes_caps))
    return outlines[:, :, ::-1]


def draw_channel(ax, Lx: float, Lz: float, wall_width: float = 3.0, end_width: float = 0.8) -> None:
    """The side walls (solid, at x = ±Lx/2) and the open ends (dashed, at z = ±Lz/2) on axes
    with z horizontal."""
    L, half_w = 0.5 * Lz, 0.5 * Lx
    for y in (-half_w, half_w):
        ax.plot([-L, L], [y, y], color=WALL_COLOR, lw=wall_width, solid_capstyle="butt")
    for zz in (-L, L):
        ax.plot([zz, zz], [-half_w, half_w], color=WALL_COLOR, lw=end_width, ls=(0, (4, 4)))


def channel_margin(Lz: float, ell0: float) -> float:
    """Room beyond the open ends for the half of a rod (up to ~2ℓ0 long) whose centre is
    still inside."""
    return max(1.2 * ell0, 0.03 * Lz)


def orientation_colours(orientation, cmap=None, norm=None) -> np.ndarray:
    """RGBA per rod from its angle to the channel axis on the cyclic map."""
    cmap = cmap or plt.get_cmap(COLOR_MAP)
    norm = norm or matplotlib.colors.Normalize(vmin=-90.0, vmax=90.0)
    return cmap(norm(axis_angle_to_z(orientation)))


def nematic_q(orientation: np.ndarray) -> float:
    """Q = [⟨cos 2φ⟩² + ⟨sin 2φ⟩²]^{1/2} (MODEL.md §8) of a set of axes."""
    phi = np.radians(axis_angle_to_z(orientation))
    if phi.size == 0:
        return 0.0
    return float(np.hypot(np.mean(np.cos(2 * phi)), np.mean(np.sin(2 * phi))))


class ChannelFigure:
    """A figure of the channel that redraws one frame after another (movie frames reuse it)."""

    def __init__(self, Lx: float, Lz: float, size: Tuple[int, int] = (1200, 800), dpi: int = 100,
                 length_includes_caps: bool = True, ell0: float = 4.0):
        self.Lx, self.Lz = float(Lx), float(Lz)
        self.size = (int(size[0]), int(size[1]))
        self.dpi = int(dpi)
        self.caps = bool(length_includes_caps)
        w, h = self.size
        self.fig = plt.figure(figsize=(w / self.dpi, h / self.dpi), dpi=self.dpi,
                              facecolor=BACKGROUND)
        # Channel axes on the left, the colour key on the right.
        self.ax = self.fig.add_axes([0.05, 0.08, 0.80, 0.82], facecolor=BACKGROUND)
        self.cax = self.fig.add_axes([0.88, 0.15, 0.025, 0.68])
        L, half_w = 0.5 * self.Lz, 0.5 * self.Lx
        ax = self.ax
        ax.set_aspect("equal")
        margin = channel_margin(self.Lz, ell0)
        ax.set_xlim(-L - margin, L + margin)
        ax.set_ylim(-half_w - 1.0, half_w + 1.0)
        draw_channel(ax, self.Lx, self.Lz)
        ax.set_xlabel("z [d]  (channel axis; open ends dashed)", color=WALL_COLOR)
        ax.set_ylabel("x [d]", color=WALL_COLOR)
        ax.tick_params(colors=WALL_COLOR)
        for spine in ax.spines.values():
            spine.set_visible(False)
        self.norm = matplotlib.colors.Normalize(vmin=-90.0, vmax=90.0)
        self.cmap = plt.get_cmap(COLOR_MAP)
        self.rods = PolyCollection([], closed=True, linewidths=0.3, edgecolors="#000000")
        ax.add_collection(self.rods)
        bar = self.fig.colorbar(matplotlib.cm.ScalarMappable(norm=self.norm, cmap=self.cmap),
                                cax=self.cax, ticks=[-90, -45, 0, 45, 90])
        bar.set_label("angle to the channel axis φ [deg]\n(cyclic: ±90° is one orientation)",
                      color=WALL_COLOR)
        bar.ax.tick_params(colors=WALL_COLOR)
        self.title = self.fig.suptitle("", color="#f0f0f0", fontsize=13)

    def draw(self, position, orientation, length, time: float, q: Optional[float] = None,
             note: str = "") -> None:
        """Puts one frame's rods in the figure. `q`: Q of the sample (computed when None)."""
        self.rods.set_verts(rod_polygons(position, orientation, length, self.caps))
        self.rods.set_facecolors(orientation_colours(orientation, self.cmap, self.norm))
        n = int(np.asarray(length).size)
        q_value = nematic_q(orientation) if q is None else float(q)
        self.title.set_text(f"t = {time:.2f}    N = {n}    Q = {q_value:.3f}"
                            + (f"    {note}" if note else ""))

    def save(self, path: str) -> str:
        directory = os.path.dirname(os.path.abspath(path))
        os.makedirs(directory, exist_ok=True)
        self.fig.savefig(path, dpi=self.dpi, facecolor=BACKGROUND)
        return path

    def close(self) -> None:
        plt.close(self.fig)


def _q_at(run, step: int) -> Optional[float]:
    try:
        q = run.observable("Q")
    except KeyError:
        return None
    k = np.searchsorted(q.step, step)
    return float(q.value[k]) if k < len(q) and q.step[k] == step else None


def _figure_for(run, size, dpi) -> ChannelFigure:
    p = run.parameters(-1)
    return ChannelFigure(p["Lx"], p["Lz"], size=size, dpi=dpi,
                         length_includes_caps=bool(p.get("length_includes_caps", True)),
                         ell0=float(p.get("ell0", 4.0)))


def render_snapshot(run, index: int, path: str, size: Tuple[int, int] = (1200, 800),
                    dpi: int = 100) -> str:
    """Renders snapshot `index` of a run (reader.Run; −1: the last) to a PNG; returns the path."""
    frame = run.snapshot(index)
    fig = _figure_for(run, size, dpi)
    try:
        fig.draw(frame.position, frame.orientation, frame.length, frame.time,
                 _q_at(run, frame.step), note=f"step {frame.step}")
        return fig.save(path)
    finally:
        fig.close()


def render_frames(run, directory: str, start: int = 0, stop: Optional[int] = None,
                  every: int = 1, size: Tuple[int, int] = (1200, 800), dpi: int = 100,
                  prefix: str = "frame") -> List[str]:
    """Movie frames: snapshots [start, stop) with a stride, to <directory>/<prefix>_NNNNN.png,
    numbered from 0 so that ``ffmpeg -i frame_%05d.png`` reads them. Returns the paths."""
    fig = _figure_for(run, size, dpi)
    paths = []
    try:
        for k, frame in enumerate(run.snapshots(start, stop, every)):
            fig.draw(frame.position, frame.orientation, frame.length, frame.time,
                     _q_at(run, frame.step), note=f"step {frame.step}")
            paths.append(fig.save(os.path.join(directory, f"{prefix}_{k:05d}.png")))
    finally:
        fig.close()
    return paths


def png_size(path: str) -> Tuple[int, int]:
    """(width, height) of a PNG from its header."""
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise ValueError(f"'{path}' is not a PNG file")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def parse_size(text: str) -> Tuple[int, int]:
    """'1200x800' -> (1200, 800)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"size '{text}': expected WIDTHxHEIGHT in pixels, e.g. 1200x800") from None
    if w < 100 or h < 100:
        raise ValueError(f"size '{text}': at least 100x100 pixels")
    return w, h


def frame_range(text: str) -> Tuple[int, Optional[int], int]:
    """'A:B[:S]' (Python slice syntax, B and S optional) -> (start, stop, step)."""
    parts = text.split(":")
    if not 1 <= len(parts) <= 3:
        raise ValueError(f"frames '{text}': expected START:STOP[:EVERY]")
    vals: List[Optional[int]] = [int(p) if p.strip() else None for p in parts] + [None] * (3 - len(parts))
    start = vals[0] if vals[0] is not None else 0
    if len(parts) == 1:
        return start, start + 1 if start != -1 else None, 1
    return start, vals[1], vals[2] or 1


__all__: Sequence[str] = [
    "ChannelFigure", "capsule_outlines", "half_lengths", "axis_angle_to_z", "nematic_q",
    "rod_polygons", "draw_channel", "channel_margin", "orientation_colours",
    "render_snapshot", "render_frames", "png_size", "parse_size", "frame_range",
]
