"""The numbers of a scan run, and the scan's table (``scan.csv``, ``scan.md``).

Per run, over its window (the second half of the run, never before t = 20: t ≥ max(T/2, 20),
T the run's end; a run shorter than 20 uses its second half; a run that stopped or is not
finished uses what exists, T = the last sample, and is marked):

  ⟨Q⟩ and its Flyvbjerg–Petersen block-averaging error (``timeseries.block_average``; ``*``
  when the blocking curve has no plateau: the error is then a lower bound), the 10th percentile
  of Q (numpy's linear interpolation), the fraction of samples with Q < 0.9, min Q, ⟨N⟩,
  ⟨N_c⟩ with its min and max, and ⟨P_x⟩ = −⟨σ_xx⟩, ⟨P_z⟩ = −⟨σ_zz⟩ in the engine's paper
  normalization (Love–Weber is twice it) with their block errors.

The metric functions take plain arrays; ``read_record`` reads what they need from a run
directory through ``reader``.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import asdict, dataclass, fields
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import reader, timeseries

kWindowFloor = 20.0       # the window never starts before this time
kDisorderedBelow = 0.9    # the "time disordered" threshold on Q
kPercentile = 10.0
kNearOne = 0.999          # above it, Q is written as 1 − (1 − Q)

# Where a record keeps P_x and P_z, tried in order: (observable, factor to P in the paper
# normalization). The engine writes pressure_x = −sigma_paper_xx; older records only σ.
kPressureSources = {
    "x": (("pressure_x", 1.0), ("sigma_paper_xx", -1.0), ("sigma_love_xx", -0.5)),
    "z": (("pressure_z", 1.0), ("sigma_paper_zz", -1.0), ("sigma_love_zz", -0.5)),
}


# ---------------------------------------------------------------------------------------------
# Metric functions on arrays


def window_start(t_end: float, floor: float = kWindowFloor) -> float:
    """First time of the averaging window of a run that ends at ``t_end``: max(t_end/2, floor),
    or t_end/2 for a run that ends before ``floor``."""
    return max(0.5 * t_end, floor) if t_end > floor else 0.5 * t_end


def window_mask(t: np.ndarray, t_from: float, t_to: float) -> np.ndarray:
    """t_from ≤ t ≤ t_to, with a rounding allowance (sample times are sums of Δt_s)."""
    t = np.asarray(t, dtype=float)
    slack = 1e-9 * max(1.0, abs(t_to))
    return (t >= t_from - slack) & (t <= t_to + slack)


def mean_and_error(x) -> Tuple[float, float, bool]:
    """(mean, block-averaging standard error, whether the blocking curve has a plateau);
    NaNs for no samples."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return math.nan, math.nan, False
    b = timeseries.block_average(x)
    return b.mean, b.stderr, b.converged


def percentile(x, q: float = kPercentile) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.percentile(x, q)) if x.size else math.nan


def fraction_below(x, threshold: float = kDisorderedBelow) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.mean(x < threshold)) if x.size else math.nan


def mean_and_range(x) -> Tuple[float, float, float]:
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    return float(np.mean(x)), float(np.min(x)), float(np.max(x))


def pressure_source(names: Sequence[str], axis: str) -> Optional[Tuple[str, float]]:
    """(observable, factor) giving P along ``axis`` ('x' or 'z') in the paper normalization."""
    for name, factor in kPressureSources[axis]:
        if name in names:
            return name, factor
    return None


# ---------------------------------------------------------------------------------------------
# A run's record


@dataclass
class Record:
    """What the scan reads of one run: the sample times and series, the last snapshot."""

    t: np.ndarray
    q: np.ndarray
    n: np.ndarray
    nc: np.ndarray
    px: np.ndarray
    pz: np.ndarray
    params: Dict[str, object]
    frame: Optional[reader.Frame] = None


def read_record(directory: str, with_frame: bool = True) -> Optional[Record]:
    """The record of a run directory; None when it has none yet (a run not started)."""
    if not reader.segment_paths(directory):
        return None
    with reader.open_run(directory) as run:
        names = run.observable_names()
        q = run.observable("Q")
        n = len(q)

        def series(name, factor=1.0):
            if name not in names:
                return np.full(n, np.nan)
            v = np.asarray(run.observable(name).value[:n], dtype=float) * factor
            return np.concatenate([v, np.full(n - v.size, np.nan)])

        px = pressure_source(names, "x")
        pz = pressure_source(names, "z")
        frame = None
        if with_frame and run.snapshot_count():
            frame = run.snapshot(-1)
        return Record(
            t=np.asarray(q.time, dtype=float), q=np.asarray(q.value, dtype=float),
            n=series("n_rods"), nc=series("n_columns"),
            px=series(*px) if px else np.full(n, np.nan),
            pz=series(*pz) if pz else np.full(n, np.nan),
            params=run.parameters(-1), frame=frame)


# ---------------------------------------------------------------------------------------------
# A run's row


@dataclass(frozen=True)
class RunMetrics:
    """One row of the scan table (NaN where the run has no samples)."""

    variant: str
    ell0: float
    mu: float
    seed: int
    t_end: float               # the end time asked for
    status: str                # done | stopped | failed | incomplete | not started
    t_reached: float
    window_from: float
    window_to: float
    partial: bool              # the window is not the full run's (stopped, failed, incomplete)
    samples: int
    q_mean: float
    q_se: float
    q_se_plateau: bool
    q_p10: float
    q_frac_below: float
    q_min: float
    n_mean: float
    nc_mean: float
    nc_min: float
    nc_max: float
    px_mean: float
    px_se: float
    pz_mean: float
    pz_se: float
    message: str
    name: str


kNaN = math.nan


def _t_of_step(step: Optional[int], params: Dict[str, object], last: float) -> float:
    dt = params.get("dt") if params else None
    if step is None or not dt:
        return last
    return max(last, step * float(dt))


def metrics(name: str, variant: str, ell0: float, mu: float, seed: int, t_end: float,
            status: str, record: Optional[Record], message: str = "",
            failed_step: Optional[int] = None) -> RunMetrics:
    """The row of one run from its record (None: nothing recorded yet)."""
    coords = dict(variant=variant, ell0=ell0, mu=mu, seed=seed, t_end=t_end, name=name)
    if record is None or record.t.size == 0:
        t_reached = 0.0 if record is None else _t_of_step(failed_step, record.params, 0.0)
        return RunMetrics(status=status, t_reached=t_reached, window_from=kNaN, window_to=kNaN,
                          partial=status != "done", samples=0, q_mean=kNaN, q_se=kNaN,
                          q_se_plateau=False, q_p10=kNaN, q_frac_below=kNaN, q_min=kNaN,
                          n_mean=kNaN, nc_mean=kNaN, nc_min=kNaN, nc_max=kNaN, px_mean=kNaN,
                          px_se=kNaN, pz_mean=kNaN, pz_se=kNaN, message=message, **coords)
    last = float(record.t[-1])
    done = status == "done"
    t_to = t_end if done else last
    t_from = window_start(t_to)
    keep = window_mask(record.t, t_from, t_to)
    q = record.q[keep]
    q_mean, q_se, q_plateau = mean_and_error(q)
    nc_mean, nc_min, nc_max = mean_and_range(record.nc[keep])
    px_mean, px_se, _ = mean_and_error(record.px[keep])
    pz_mean, pz_se, _ = mean_and_error(record.pz[keep])
    return RunMetrics(
        status=status,
        t_reached=_t_of_step(failed_step, record.params, last) if status != "done" else last,
        window_from=t_from, window_to=t_to, partial=not done, samples=int(q.size),
        q_mean=q_mean, q_se=q_se, q_se_plateau=q_plateau, q_p10=percentile(q),
        q_frac_below=fraction_below(q), q_min=float(np.min(q)) if q.size else kNaN,
        n_mean=float(np.mean(record.n[keep])) if q.size else kNaN,
        nc_mean=nc_mean, nc_min=nc_min, nc_max=nc_max,
        px_mean=px_mean, px_se=px_se, pz_mean=pz_mean, pz_se=pz_se, message=message, **coords)


# ---------------------------------------------------------------------------------------------
# Formatting


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def fmt_error(se: float) -> str:
    if not _finite(se):
        return "?"
    return f"{se:.4f}" if se >= 1e-4 else f"{se:.1e}"


def fmt_q(q: float, se: Optional[float] = None, plateau: bool = True) -> str:
    """Q to 4 decimals; above 0.999 as 1 − (1 − Q) in scientific notation, so that 0.99997 and
    1 differ on the page. With an error: ``± se`` (``*``: no plateau, a lower bound)."""
    if not _finite(q):
        return "—"
    text = f"1 − {1.0 - q:.1e}" if q > kNearOne else f"{q:.4f}"
    if se is not None:
        text += f" ± {fmt_error(se)}" + ("" if plateau else "*")
    return text


def fmt_number(x: float, digits: int = 3) -> str:
    if not _finite(x):
        return "—"
    if x != 0 and (abs(x) >= 10 ** digits or abs(x) < 10 ** -(digits - 1)):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def short_message(message: str) -> str:
    """rodd's stop message without its prefix and its advice: 'overlap 0.205 d exceeds
    max_overlap = 0.2 between rods 4 and 5 (delta 0.205)'."""
    m = re.sub(r"^simulation stopped:\s*", "", message.strip())
    m = re.sub(r"^step \d+:\s*", "", m)
    return m.split("; ")[0]


def status_text(row: RunMetrics) -> str:
    if row.status == "stopped":
        return f"stopped at t ≈ {row.t_reached:.3g}: {short_message(row.message)}"
    if row.status == "failed":
        return f"failed at t ≈ {row.t_reached:.3g}: {short_message(row.message)}"
    if row.status == "incomplete":
        return f"incomplete (t = {row.t_reached:.4g} of {row.t_end:g})"
    return row.status


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


kMdColumns = ("variant", "ℓ0", "μ", "seed", "t", "status", "window", "⟨Q⟩ ± err",
              "Q 10th pct", "Q < 0.9", "⟨N⟩", "⟨N_c⟩ (min–max)", "⟨P_x⟩", "⟨P_z⟩")


def md_row(row: RunMetrics) -> List[str]:
    window = ("—" if not _finite(row.window_from)
              else f"{row.window_from:.4g}–{row.window_to:.4g}" + (" (partial)" if row.partial else ""))
    nc = ("—" if not _finite(row.nc_mean)
          else f"{row.nc_mean:.2f} ({row.nc_min:g}–{row.nc_max:g})")
    return [row.variant, f"{row.ell0:g}", f"{row.mu:g}", str(row.seed), f"{row.t_reached:.4g}",
            status_text(row), window, fmt_q(row.q_mean, row.q_se, row.q_se_plateau),
            fmt_q(row.q_p10), "—" if not _finite(row.q_frac_below) else f"{row.q_frac_below:.3f}",
            "—" if not _finite(row.n_mean) else f"{row.n_mean:.0f}", nc,
            fmt_number(row.px_mean), fmt_number(row.pz_mean)]


def sort_rows(rows: Sequence[RunMetrics]) -> List[RunMetrics]:
    return sorted(rows, key=lambda r: (r.variant, r.ell0, r.mu, r.seed))


def write_csv(rows: Sequence[RunMetrics], path: str) -> str:
    names = [f.name for f in fields(RunMetrics)]
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in sort_rows(rows):
            d = asdict(row)
            w.writerow([_csv_value(d[n]) for n in names])
    os.replace(tmp, path)
    return path


def _csv_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.10g}"
    return str(v)


def read_csv(path: str) -> List[Dict[str, str]]:
    with open(path, encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def write_markdown(rows: Sequence[RunMetrics], path: str, header: Sequence[str] = (),
                   pictures: Sequence[str] = (), descriptions: Optional[Dict[str, str]] = None) -> str:
    lines = ["# Scan", ""]
    lines += list(header)
    lines += [
        "",
        f"Window: t ≥ max(T/2, {kWindowFloor:g}) up to the run's end T (a run shorter than "
        f"{kWindowFloor:g} uses its second half; a run that stopped or is unfinished uses what "
        "exists: \"partial\"). ⟨Q⟩ ± the block-averaging error (`*`: no plateau, a lower "
        f"bound); Q > {kNearOne} is written 1 − (1 − Q). \"Q < 0.9\": the fraction of samples. "
        "N_c: the engine's column count (median over lines z = const). P_x = −σ_xx and "
        "P_z = −σ_zz of the engine's paper normalization (Love–Weber is twice it) [mass/time²].",
        "",
        "| " + " | ".join(kMdColumns) + " |",
        "|" + "---|" * len(kMdColumns),
    ]
    for row in sort_rows(rows):
        lines.append("| " + " | ".join(_md_cell(c) for c in md_row(row)) + " |")
    if descriptions:
        lines += ["", "## Variants", ""]
        for name in sorted(descriptions):
            lines.append(f"- `{name}`: {descriptions[name]}")
    if pictures:
        lines += ["", "## Pictures", ""]
        lines += [f"- [{p}]({p})" for p in pictures]
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)
    return path


__all__ = [
    "Record", "RunMetrics", "fmt_number", "fmt_q", "fraction_below", "mean_and_error",
    "mean_and_range", "metrics", "percentile", "pressure_source", "read_csv", "read_record",
    "short_message", "status_text", "window_mask", "window_start", "write_csv", "write_markdown",
]
