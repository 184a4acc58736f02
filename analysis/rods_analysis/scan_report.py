"""The scan's report: every run of an out directory (``scan.json``) as a row of ``scan.csv``
and ``scan.md``, its Q(t) picture, the variants' overlays and the contact sheet.

Written at the end of every ``analysis/scan`` invocation and by ``--report-only``; it reads
only the out directory (no rodd needed).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence

from . import launcher, reader, scan, scan_metrics, scan_pictures
from .scan_metrics import RunMetrics, fmt_q

kCsv = "scan.csv"
kMarkdown = "scan.md"
kQtDir = "q_t"
kOverlayDir = "overlays"
kContactSheet = "contact_sheet.png"


@dataclass
class Row:
    run: scan.ScanRun
    metrics: RunMetrics
    record: Optional[scan_metrics.Record]


def status_of(out: str, run: scan.ScanRun):
    """(status, message, failed step) of a run from its markers and record."""
    if launcher.is_done(out, run.spec()):
        return "done", "", None
    failure = scan.read_failure(out, run)
    if failure is not None:
        return ("stopped" if failure.simulation_error else "failed"), failure.message, failure.step
    if reader.segment_paths(scan.run_dir(out, run)):
        return "incomplete", "", None
    return "not started", "", None


def collect(out: str, manifest: scan.Manifest, log: Callable[[str], None] = print) -> List[Row]:
    rows = []
    for run in sorted(manifest.runs.values(), key=scan.ScanRun.sort_key):
        status, message, step = status_of(out, run)
        try:
            record = scan_metrics.read_record(scan.run_dir(out, run))
        except (reader.RecordError, OSError, KeyError) as err:
            log(f"  {run.name}: the record cannot be read: {err}")
            record, message = None, message or f"record unreadable: {err}"
        m = scan_metrics.metrics(run.name, run.variant, run.ell0, run.mu, run.seed, run.until,
                                 status, record, message, step)
        rows.append(Row(run, m, record))
    return rows


def _newest_mtime(directory: str) -> float:
    newest = 0.0
    try:
        for entry in os.scandir(directory):
            if entry.is_file():
                newest = max(newest, entry.stat().st_mtime)
    except FileNotFoundError:
        pass
    return newest


def _panel_summary(m: RunMetrics, frame) -> str:
    nc = f"{m.nc_mean:.1f}" if scan_metrics._finite(m.nc_mean) else "—"
    head = f"⟨Q⟩ {fmt_q(m.q_mean)}   N_c {nc}"
    if m.status == "done":
        return head + (f"   t = {frame.time:.4g}" if frame is not None else "")
    return f"{m.status} t ≈ {m.t_reached:.3g}   " + head


def _stale(path: str, newest_input: float) -> bool:
    return not os.path.exists(path) or os.path.getmtime(path) < newest_input


def draw_pictures(out: str, rows: Sequence[Row], log: Callable[[str], None] = print,
                  force: bool = False) -> List[str]:
    """The Q(t) picture of each run with samples, one overlay per variant, the contact sheet;
    returns their paths relative to ``out``. A picture is redrawn only when a run it shows
    changed since (or scan.json did), unless ``force``."""
    drawn = []
    curves: Dict[str, List[scan_pictures.Curve]] = {}
    listed = os.path.getmtime(os.path.join(out, scan.kManifest)) if not force else float("inf")
    changed = {row.run.name: max(listed, _newest_mtime(scan.run_dir(out, row.run))) for row in rows}
    for row in rows:
        m, rec = row.metrics, row.record
        if rec is None or rec.t.size == 0:
            continue
        rel = os.path.join(kQtDir, row.run.name + ".png")
        path = os.path.join(out, rel)
        if _stale(path, changed[row.run.name]):
            window = (m.window_from, m.window_to) if m.samples else None
            scan_pictures.q_timeseries(path, f"{row.run.name}: {scan_metrics.status_text(m)}",
                                       rec.t, rec.q, window, m.q_mean)
        drawn.append(rel)
        curves.setdefault(row.run.variant, []).append(
            scan_pictures.Curve(row.run.variant, row.run.ell0, row.run.mu, row.run.seed, rec.t, rec.q))
    for variant, cs in sorted(curves.items()):
        rel = os.path.join(kOverlayDir, variant + ".png")
        newest = max(changed[r.run.name] for r in rows if r.run.variant == variant)
        if _stale(os.path.join(out, rel), newest):
            scan_pictures.variant_overlay(os.path.join(out, rel), variant, cs)
        drawn.append(rel)
    panels = []
    for row in rows:
        rec, m = row.record, row.metrics
        params = rec.params if rec is not None else {}
        frame = rec.frame if rec is not None else None
        panels.append(scan_pictures.Panel(
            row.run.variant, row.run.ell0, row.run.mu, row.run.seed, frame,
            float(params.get("Lx", row.run.params.get("Lx", 55.0))),
            float(params.get("Lz", row.run.params.get("Lz", 55.0))),
            bool(params.get("length_includes_caps", True)),
            _panel_summary(m, frame), warn=m.status != "done"))
    if panels and _stale(os.path.join(out, kContactSheet), max(changed.values())):
        scan_pictures.contact_sheet(
            os.path.join(out, kContactSheet), panels,
            "final snapshots: rows variant × ℓ0, columns μ × seed",
            "orange label: the run stopped or is unfinished (its last snapshot)")
    if panels:
        drawn.append(kContactSheet)
    return drawn


def write_report(out: str, manifest: scan.Manifest, header: Sequence[str] = (),
                 log: Callable[[str], None] = print,
                 notes: Optional[Dict[str, str]] = None, force: bool = False) -> List[Row]:
    """scan.csv, scan.md and the pictures of every run in the out directory; ``notes``: a
    variant's description (its [scan] description) by name; ``force``: redraw every picture."""
    rows = collect(out, manifest, log)
    metrics = [r.metrics for r in rows]
    scan_metrics.write_csv(metrics, os.path.join(out, kCsv))
    pictures = draw_pictures(out, rows, log, force)
    descriptions = {}
    for r in rows:
        if r.run.variant not in descriptions:
            note = (notes or {}).get(r.run.variant, "")
            descriptions[r.run.variant] = (f"{note} — " if note else "") + _variant_line(r.run)
    counts = {}
    for m in metrics:
        counts[m.status] = counts.get(m.status, 0) + 1
    lines = list(header) + [
        "",
        f"{len(rows)} runs in `{out}`: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
        + ". Columns of every number at full precision: [scan.csv](scan.csv).",
    ]
    scan_metrics.write_markdown(metrics, os.path.join(out, kMarkdown), lines,
                                [p for p in pictures if not p.startswith(kQtDir)]
                                + [p for p in pictures if p.startswith(kQtDir)], descriptions)
    return rows


def _variant_line(run: scan.ScanRun) -> str:
    keys = {k: v for k, v in run.params.items() if k not in ("ell0", "mu", "seed")}
    text = ", ".join(f"{k} = {v}" for k, v in keys.items()) or "the engine's defaults"
    if run.changes:
        text += "; set " + ", ".join(c.option() for c in run.changes)
    return text


__all__ = ["Row", "collect", "draw_pictures", "status_of", "write_report"]
