"""The scan's pictures: Q(t) of each run, Q(t) of a variant's runs together, and the contact
sheet of the final snapshots of all runs.

The contact sheet has one row per (variant, ℓ0) and one column per (μ, seed); each panel is
``kPanelPx`` square, the channel drawn as in ``picture`` (z horizontal, true aspect ratio, rods
as capsules coloured by their angle to the channel axis on the cyclic map) under two lines of
label: variant, ℓ0, μ, seed; ⟨Q⟩, N_c and the time of the snapshot (or where the run stopped).

Needs matplotlib (Agg backend).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from . import picture  # noqa: E402
from .scan_metrics import fmt_q  # noqa: E402
from .reader import Frame  # noqa: E402

kDpi = 100
kQtSize = (1000, 380)          # pixels of a run's Q(t) picture
kFloor = 1e-9                  # 1 − Q below it is drawn at it (log axis)
kPanelPx = 320                 # contact sheet: one panel, square
kLabelPx = 38                  # its two lines of label
kPadPx = 10                    # left and right margin of the sheet
kHeaderPx = 50                 # the sheet's title
kFooterPx = 92                 # the colour key and the note
kLabelColour = "#f0f0f0"
kWarnColour = "#ffb347"


def _save(fig, path: str) -> str:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = f"{path}.{os.getpid()}.tmp.png"  # --report-only may write beside a running scan
    fig.savefig(tmp, dpi=kDpi, facecolor=fig.get_facecolor())
    plt.close(fig)
    os.replace(tmp, path)
    return path


def one_minus(q) -> np.ndarray:
    """1 − Q for a log axis, floored at ``kFloor``."""
    return np.maximum(1.0 - np.asarray(q, dtype=float), kFloor)


def q_timeseries(path: str, title: str, t, q, window: Optional[Tuple[float, float]] = None,
                 mean: Optional[float] = None) -> str:
    """Q(t) on the left, 1 − Q(t) on a log axis on the right; the averaging window shaded."""
    w, h = kQtSize
    fig, (lin, log) = plt.subplots(1, 2, figsize=(w / kDpi, h / kDpi), dpi=kDpi)
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    lin.plot(t, q, lw=0.8, color="C0")
    log.semilogy(t, one_minus(q), lw=0.8, color="C0")
    log.axhline(1.0 - 0.9, color="0.5", ls=":", lw=0.8, label="Q = 0.9")
    for ax in (lin, log):
        if window is not None:
            ax.axvspan(window[0], window[1], color="C1", alpha=0.12, lw=0, label="window")
        ax.set_xlabel("t")
    if mean is not None and np.isfinite(mean):
        lin.axhline(mean, color="C1", lw=0.8, ls="--", label=f"⟨Q⟩ = {fmt_q(mean)}")
        log.axhline(max(1.0 - mean, kFloor), color="C1", lw=0.8, ls="--", label="1 − ⟨Q⟩")
    lin.set_ylabel("Q")
    log.set_ylabel(f"1 − Q  (floored at {kFloor:g})")
    lin.legend(loc="lower left", fontsize=7)
    log.legend(loc="lower left", fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.14, top=0.86, wspace=0.25)
    return _save(fig, path)


@dataclass(frozen=True)
class Point:
    """Where a run sits in the grid."""

    variant: str
    ell0: float
    mu: float
    seed: int


@dataclass(frozen=True)
class Curve(Point):
    """One run's Q(t) in a variant's overlay."""

    t: np.ndarray
    q: np.ndarray


def variant_overlay(path: str, variant: str, curves: Sequence[Curve]) -> str:
    """One row per ℓ0: Q(t) and 1 − Q(t) of every (μ, seed), coloured by μ, dashed by seed."""
    ell0s = sorted({c.ell0 for c in curves})
    mus = sorted({c.mu for c in curves})
    seeds = sorted({c.seed for c in curves})
    cmap = plt.get_cmap("plasma")  # up to 0.85: its last yellows vanish on white
    colour = {mu: cmap(0.85 * k / max(1, len(mus) - 1)) for k, mu in enumerate(mus)}
    styles = ["-", "--", ":", "-."]
    style = {s: styles[k % len(styles)] for k, s in enumerate(seeds)}
    fig, axes = plt.subplots(len(ell0s), 2, figsize=(12, 2.8 * len(ell0s) + 0.7), dpi=kDpi,
                             squeeze=False)
    for row, ell0 in enumerate(ell0s):
        lin, log = axes[row]
        for c in sorted((c for c in curves if c.ell0 == ell0), key=lambda c: (c.mu, c.seed)):
            kw = dict(color=colour[c.mu], ls=style[c.seed], lw=0.8, label=f"μ = {c.mu:g}, s{c.seed}")
            lin.plot(c.t, c.q, **kw)
            log.semilogy(c.t, one_minus(c.q), **kw)
        lin.set_ylabel(f"Q   (ℓ0 = {ell0:g})")
        log.set_ylabel("1 − Q")
        log.legend(fontsize=6, loc="lower left", ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("t")
    fig.suptitle(f"variant {variant}: Q(t) of every run", fontsize=11)
    top = 1 - 0.5 / fig.get_size_inches()[1]
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.5 / fig.get_size_inches()[1], top=top,
                        wspace=0.22, hspace=0.3)
    return _save(fig, path)


@dataclass(frozen=True)
class Panel(Point):
    """One run on the contact sheet."""

    frame: Optional[Frame]
    lx: float
    lz: float
    length_includes_caps: bool
    summary: str          # second label line: ⟨Q⟩, N_c, t
    warn: bool = False    # the run stopped or is unfinished (label in orange)


def sheet_layout(panels: Sequence[Panel]) -> Tuple[List[Tuple[str, float]], List[Tuple[float, int]]]:
    """Rows (variant, ℓ0) and columns (μ, seed) of the contact sheet, sorted."""
    rows = sorted({(p.variant, p.ell0) for p in panels})
    cols = sorted({(p.mu, p.seed) for p in panels})
    return rows, cols


def contact_sheet_size(n_rows: int, n_cols: int) -> Tuple[int, int]:
    """(width, height) in pixels of a contact sheet with that many rows and columns."""
    return 2 * kPadPx + n_cols * kPanelPx, kHeaderPx + n_rows * kPanelPx + kFooterPx


def _fitting_size(text: str, width_px: float, largest: float) -> float:
    """A font size (points) at which ``text`` fits in ``width_px`` (DejaVu Sans averages
    about 0.6 em per character)."""
    return max(5.0, min(largest, width_px / (0.6 * max(1, len(text)) * kDpi / 72)))


def _draw_panel(fig, box, p: Panel, cmap, norm) -> None:
    """``box``: (left, bottom, width, height) of the panel in figure fractions."""
    x0, y0, w, h = box
    W, H = fig.get_size_inches() * kDpi
    label_h = kLabelPx / H
    title = f"{p.variant}   ℓ0 = {p.ell0:g}   μ = {p.mu:g}   seed {p.seed}"
    fig.text(x0 + w / 2, y0 + h - 3 / H, title, ha="center", va="top",
             fontsize=_fitting_size(title, kPanelPx - 8, 8.5), color=kLabelColour)
    fig.text(x0 + w / 2, y0 + h - 20 / H, p.summary, ha="center", va="top",
             fontsize=_fitting_size(p.summary, kPanelPx - 8, 8),
             color=kWarnColour if p.warn else kLabelColour)
    ax = fig.add_axes([x0 + 4 / W, y0 + 4 / H, w - 8 / W, h - label_h - 6 / H],
                      facecolor=picture.BACKGROUND)
    ax.set_aspect("equal", adjustable="box", anchor="C")
    ell0 = p.ell0
    margin = picture.channel_margin(p.lz, ell0)
    ax.set_xlim(-0.5 * p.lz - margin, 0.5 * p.lz + margin)
    ax.set_ylim(-0.5 * p.lx - 1.0, 0.5 * p.lx + 1.0)
    ax.set_axis_off()
    picture.draw_channel(ax, p.lx, p.lz, wall_width=1.5, end_width=0.5)
    if p.frame is None or p.frame.n == 0:
        ax.text(0, 0, "no snapshot", ha="center", va="center", color=kWarnColour, fontsize=9)
        return
    f = p.frame
    rods = PolyCollection(picture.rod_polygons(f.position, f.orientation, f.length,
                                               p.length_includes_caps),
                          closed=True, linewidths=0.1, edgecolors="#000000",
                          facecolors=picture.orientation_colours(f.orientation, cmap, norm))
    ax.add_collection(rods)


def contact_sheet(path: str, panels: Sequence[Panel], title: str, note: str = "") -> str:
    """All panels in a grid (``sheet_layout``), a colour key and ``note`` at the bottom."""
    rows, cols = sheet_layout(panels)
    W, H = contact_sheet_size(len(rows), len(cols))
    fig = plt.figure(figsize=(W / kDpi, H / kDpi), dpi=kDpi, facecolor=picture.BACKGROUND)
    cmap = plt.get_cmap(picture.COLOR_MAP)
    norm = matplotlib.colors.Normalize(vmin=-90.0, vmax=90.0)
    fig.text(0.5, 1 - 12 / H, title, ha="center", va="top",
             fontsize=_fitting_size(title, W - 2 * kPadPx, 12), color=kLabelColour)
    if note:
        fig.text(0.5, 5 / H, note, ha="center", va="bottom",
                 fontsize=_fitting_size(note, W - 2 * kPadPx, 8), color=kWarnColour)
    for p in panels:
        r = rows.index((p.variant, p.ell0))
        c = cols.index((p.mu, p.seed))
        left = (kPadPx + c * kPanelPx) / W
        bottom = (H - kHeaderPx - (r + 1) * kPanelPx) / H
        _draw_panel(fig, (left, bottom, kPanelPx / W, kPanelPx / H), p, cmap, norm)
    cax = fig.add_axes([0.5 - min(0.3, 300 / W), 60 / H, 2 * min(0.3, 300 / W), 10 / H])
    bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), cax=cax,
                       orientation="horizontal", ticks=[-90, -45, 0, 45, 90])
    key = "angle to the channel axis φ [deg] (cyclic: ±90° is one orientation)"
    bar.set_label(key, color=kLabelColour, fontsize=_fitting_size(key, W - 2 * kPadPx, 8))
    bar.ax.tick_params(colors=kLabelColour, labelsize=7)
    return _save(fig, path)


__all__ = [
    "Curve", "Panel", "Point", "contact_sheet", "contact_sheet_size", "one_minus", "q_timeseries",
    "sheet_layout", "variant_overlay",
]
