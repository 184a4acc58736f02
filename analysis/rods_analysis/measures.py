"""The study's measurements: from loaded runs to the numbers behind every figure and table.

Each function takes ``RunSpec``s with their loaded ``runs.Run`` and returns small dataclasses;
``figures`` draws them and ``summary`` writes them out. Stresses are the engine's "paper"
normalization (MODEL.md §8; the Love–Weber stress is twice it) in mass/time², so P_x = −σ_xx.

Error bars:
- one run: the Flyvbjerg–Petersen block-averaging standard error of the time average
  (``timeseries.block_average``) over the run's window after its transient;
- several seeds: the mean of the seed means, with the larger of the propagated error
  √(Σ se_i²)/n and the seed-to-seed standard error sd/√n (the latter only for n ≥ 2). Taking
  the larger guards against block averages that did not converge in a short window.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import continuum, correlations, hysteresis, order, powerlaw, pressure, timeseries
from .runs import Run
from .study import RunSpec, Scale

# The observables averaged for every run and stage (names of the recorder's observables).
kAveraged = ("Q", "sigma_paper_xx", "sigma_paper_zz", "n_columns", "n_rods")
# Q* when the PDF of Q shows no secondary maximum (order.q_star returns None), e.g. a channel
# that never loses order: a laminar period then means Q > 0.9. Our choice, reported with it.
kQStarFallback = 0.9
kMuDecimals = 9


@dataclass(frozen=True)
class Estimate:
    """A mean with its error bar over ``n_runs`` runs; ``converged`` if every block average was."""

    mean: float
    err: float
    n_runs: int
    converged: bool


def combine(averages: Sequence[timeseries.BlockAverage]) -> Estimate:
    """Seeds combined as described in the module docstring."""
    if not averages:
        return Estimate(float("nan"), float("nan"), 0, False)
    means = np.array([a.mean for a in averages])
    errs = np.array([a.stderr for a in averages])
    n = means.size
    within = float(np.sqrt(np.sum(errs**2)) / n)
    between = float(np.std(means, ddof=1) / np.sqrt(n)) if n >= 2 else 0.0
    return Estimate(float(means.mean()), max(within, between), n, all(a.converged for a in averages))


def window(run: Run, spec: RunSpec) -> np.ndarray:
    """Mask of the samples the analysis uses: t ≥ the spec's t_start."""
    return run.t >= spec.t_start


def run_averages(run: Run, spec: RunSpec) -> Dict[str, timeseries.BlockAverage]:
    keep = window(run, spec)
    if not np.any(keep):
        raise ValueError(
            f"run {spec.name}: no samples after t={spec.t_start} (it ends at t={run.t_end})"
        )
    return {name: timeseries.block_average(run[name][keep]) for name in kAveraged}


# --------------------------------------------------------------------------------------------
# Scans


@dataclass(frozen=True)
class ScanPoint:
    """One (ℓ0, a, μ) of the scans, seeds combined."""

    ell0: float
    a: float
    mu: float
    values: Dict[str, Estimate]
    runs: Tuple[str, ...]


def scan_points(pairs: Sequence[Tuple[RunSpec, Run]]) -> List[ScanPoint]:
    groups: Dict[Tuple[float, float, float], list] = defaultdict(list)
    for spec, run in pairs:
        if spec.kind == "scan":
            groups[(spec.ell0, spec.a, round(spec.mu, kMuDecimals))].append((spec, run))
    points = []
    for (ell0, a, mu), members in sorted(groups.items()):
        avgs = [run_averages(run, spec) for spec, run in members]
        values = {name: combine([av[name] for av in avgs]) for name in kAveraged}
        points.append(ScanPoint(ell0, a, mu, values, tuple(s.name for s, _ in members)))
    return points


# --------------------------------------------------------------------------------------------
# The hysteresis cycle


@dataclass(frozen=True)
class CycleStage:
    """One stage of the cycle (seeds combined): μ, direction (+1 up, −1 down), averages."""

    mu: float
    direction: int
    values: Dict[str, Estimate]


@dataclass(frozen=True)
class CycleResult:
    """The cycle: per-stage averages, the time series of its first seed for plotting."""

    stages: List[CycleStage]
    t: np.ndarray
    mu: np.ndarray
    series: Dict[str, np.ndarray]
    run_name: str
    settle: float


def _cycle_window(run: Run, spec: RunSpec, extra: Sequence[str] = ()):
    keep = window(run, spec)
    names = list(kAveraged) + [k for k in extra if k in run.series]
    return run.t[keep], run["mu"][keep], {k: run[k][keep] for k in names}


def cycle_result(pairs: Sequence[Tuple[RunSpec, Run]]) -> Optional[CycleResult]:
    cycles = [(s, r) for s, r in pairs if s.kind == "cycle"]
    if not cycles:
        return None
    by_stage: Dict[Tuple[float, int], list] = defaultdict(list)
    order_of: List[Tuple[float, int]] = []
    for spec, run in cycles:
        t, mu, series = _cycle_window(run, spec)
        for st in hysteresis.stage_averages(t, mu, series, settle_time=spec.settle):
            key = (round(st.mu, kMuDecimals), st.direction)
            if key not in by_stage:
                order_of.append(key)
            by_stage[key].append(st)
    stages = [
        CycleStage(
            mu, direction,
            {name: combine([s.averages[name] for s in by_stage[(mu, direction)]]) for name in kAveraged},
        )
        for mu, direction in order_of
    ]
    spec, run = cycles[0]
    t, mu, series = _cycle_window(run, spec, extra=("n_columns_q1", "n_columns_q3"))
    return CycleResult(stages, t, mu, series, spec.name, spec.settle)


def branches(result: CycleResult, name: str):
    """(mu, up_mean, up_err, down_mean, down_err) for one observable, sorted by μ. The first
    stage (μ = 0.10, reached from the filling) counts as the up branch, the turning stage too."""
    up = {s.mu: s.values[name] for s in result.stages if s.direction >= 0}
    down = {s.mu: s.values[name] for s in result.stages if s.direction < 0}
    mus = sorted(set(up) | set(down))
    nan = Estimate(float("nan"), float("nan"), 0, False)
    pick = lambda d, m, f: getattr(d.get(m, nan), f)  # noqa: E731
    return (
        np.array(mus),
        np.array([pick(up, m, "mean") for m in mus]),
        np.array([pick(up, m, "err") for m in mus]),
        np.array([pick(down, m, "mean") for m in mus]),
        np.array([pick(down, m, "err") for m in mus]),
    )


# --------------------------------------------------------------------------------------------
# Pearson correlations (MODEL.md §9) per constant-μ stage: the cycle's stages and the long runs


@dataclass(frozen=True)
class PearsonRow:
    run: str
    mu: float
    direction: int     # +1 / −1 in the cycle, 0 for a long run
    t_start: float
    t_end: float
    n: int
    q_sigma_zz: float
    q_sigma_xx: float
    q_abs_dsigma_xx: float
    abs_dq_abs_dsigma_xx: float


def pearson_rows(pairs: Sequence[Tuple[RunSpec, Run]]) -> List[PearsonRow]:
    rows = []
    for spec, run in pairs:
        if spec.kind not in ("cycle", "long"):
            continue
        keep = window(run, spec)
        t, mu = run.t[keep], run["mu"][keep]
        q, sxx, szz = (run[k][keep] for k in ("Q", "sigma_paper_xx", "sigma_paper_zz"))
        stages = correlations.stage_correlations(t, mu, q, sxx, szz, settle_time=spec.settle)
        # The cycle's first stage is the start of the up branch; a long run is one stage.
        directions, previous = {}, None
        for st in correlations.constant_stages(mu):
            if spec.kind == "long":
                directions[st.start] = 0
            else:
                directions[st.start] = 1 if previous is None else int(np.sign(st.mu - previous))
            previous = st.mu
        for c in stages:
            rows.append(
                PearsonRow(
                    spec.name, c.stage.mu, directions[c.stage.start], c.t_start, c.t_end,
                    c.q_sigma_zz.n, c.q_sigma_zz.r, c.q_sigma_xx.r, c.q_abs_dsigma_xx.r,
                    c.abs_dq_abs_dsigma_xx.r,
                )
            )
    return rows


# --------------------------------------------------------------------------------------------
# Long runs: PDFs of Q, Q*, laminar periods and their power law


@dataclass(frozen=True)
class LaminarResult:
    """The statistics of Q(t) at one μ, pooled over the long runs (seeds) at that μ."""

    mu: float
    runs: Tuple[str, ...]
    q: np.ndarray                          # pooled Q samples (after the transient)
    q_star: float
    q_star_found: bool                     # False: no secondary maximum, kQStarFallback used
    tau: np.ndarray                        # laminar periods τ_Q [time]
    fit: Optional[powerlaw.PowerLawFit]
    gof: Optional[powerlaw.GoodnessOfFit]
    vs_exponential: Optional[powerlaw.LikelihoodRatio]
    vs_lognormal: Optional[powerlaw.LikelihoodRatio]
    note: str                              # why there is no fit, if there is none
    averages: Dict[str, Estimate]


def _long_groups(pairs):
    groups: Dict[float, list] = defaultdict(list)
    for spec, run in pairs:
        if spec.kind == "long":
            groups[round(spec.mu, kMuDecimals)].append((spec, run))
    return dict(sorted(groups.items()))


def laminar_results(pairs: Sequence[Tuple[RunSpec, Run]], scale: Scale) -> List[LaminarResult]:
    out = []
    for mu, members in _long_groups(pairs).items():
        qs = [run["Q"][window(run, spec)] for spec, run in members]
        q_all = np.concatenate(qs)
        found = order.q_star(q_all)
        q_star = found if found is not None else kQStarFallback
        taus = [
            order.laminar_periods(run.t[window(run, spec)], run["Q"][window(run, spec)], q_star)
            for spec, run in members
        ]
        tau = np.concatenate(taus) if taus else np.empty(0)
        tau = tau[tau > 0]
        fit = gof = lr_exp = lr_ln = None
        note = ""
        if tau.size < max(scale.min_tail, 3):
            if q_all.size and float(q_all.min()) > q_star:
                note = (
                    f"Q stayed above Q* = {q_star:.3g} throughout (min Q = {q_all.min():.6g}): "
                    "no laminar period ends inside the window, nothing to fit"
                )
            else:
                note = (
                    f"{tau.size} laminar periods (Q > Q* = {q_star:.3g}, not touching the window "
                    f"ends): fewer than the {scale.min_tail} a fit needs"
                )
        else:
            fit = powerlaw.fit_powerlaw(tau, min_tail=scale.min_tail)
            gof = powerlaw.bootstrap_gof(tau, fit=fit, n_boot=scale.n_boot, seed=1, min_tail=scale.min_tail)
            lr_exp = powerlaw.likelihood_ratio(tau, fit, "exponential")
            lr_ln = powerlaw.likelihood_ratio(tau, fit, "lognormal")
        avgs = [run_averages(run, spec) for spec, run in members]
        averages = {name: combine([a[name] for a in avgs]) for name in kAveraged}
        out.append(
            LaminarResult(
                mu, tuple(s.name for s, _ in members), q_all, q_star, found is not None, tau,
                fit, gof, lr_exp, lr_ln, note, averages,
            )
        )
    return out


# --------------------------------------------------------------------------------------------
# Local pressures (the stress grid of the long runs)


@dataclass(frozen=True)
class PressureResult:
    """The local pressures at one μ, pooled over the long runs at that μ: the PDFs of P_x and
    P_z over every cell and field, the power-law fits of their tails (None where none fits),
    the continuum's central pressure p0 and the number of fields pooled."""

    mu: float
    px: pressure.PressurePdf
    pz: pressure.PressurePdf
    fit_x: Optional[pressure.BinnedPowerLaw]
    fit_z: Optional[pressure.BinnedPowerLaw]
    p0: float            # central pressure of the aligned continuum (paper normalization)
    n_fields: int


def _fit_range(p: np.ndarray) -> Tuple[float, float]:
    """The range of the binned power-law fit: from twice the median to the 99.9th percentile of
    the compressive values — the tail, above the bulk of the distribution (our choice)."""
    pos = p[p > 0]
    return 2.0 * float(np.median(pos)), float(np.quantile(pos, 0.999))


def _try_fit(pdf: pressure.PressurePdf, p: np.ndarray) -> Optional[pressure.BinnedPowerLaw]:
    lo, hi = _fit_range(p)
    if not hi > lo > 0:
        return None
    try:
        return pressure.fit_binned_power_law(pdf.pdf, lo, hi)
    except ValueError:
        return None


def mass_density(run: Run, keep: np.ndarray) -> float:
    """ρ = ⟨Σ m⟩ / (L_x L_z), Σ m = N · mean length (line mass model, ρ_l = 1)."""
    total = run["n_rods"][keep] * run["mean_length"][keep]
    return float(np.mean(total)) / (float(run.params["Lx"]) * float(run.params["Lz"]))


def pressure_results(pairs: Sequence[Tuple[RunSpec, Run]]) -> List[PressureResult]:
    out = []
    for mu, members in _long_groups(pairs).items():
        xx, zz, rhos = [], [], []
        for spec, run in members:
            if run.grid is None:
                continue
            keep = run.grid.t >= spec.t_start
            xx.append(run.grid.xx[keep])
            zz.append(run.grid.zz[keep])
            rhos.append(mass_density(run, window(run, spec)))
        if not xx:
            continue
        sxx, szz = np.concatenate(xx), np.concatenate(zz)
        px_pdf, pz_pdf = pressure.pressure_pdfs(sxx, szz)
        p_x, p_z = pressure.local_pressures(sxx, szz)
        spec, run = members[0]
        p0 = continuum.kPaperPerLove * continuum.central_pressure(
            float(np.mean(rhos)), spec.a, mu, 0.5 * float(run.params["Lz"])
        )
        out.append(
            PressureResult(mu, px_pdf, pz_pdf, _try_fit(px_pdf, p_x), _try_fit(pz_pdf, p_z), p0, sxx.shape[0])
        )
    return out


# --------------------------------------------------------------------------------------------
# Stress profile along the channel against the continuum line


@dataclass(frozen=True)
class ProfileResult:
    run: str
    mu: float
    a: float
    z: np.ndarray          # cell centres along the channel [d]
    p_zz: np.ndarray       # −⟨σ_zz^paper⟩(z), averaged over x and time
    err: np.ndarray        # block-averaging error of each point
    rho: float
    half_length: float

    def continuum(self, z, inertia: bool = True) -> np.ndarray:
        f = continuum.love_stress_zz if inertia else continuum.love_stress_zz_overdamped
        return -continuum.kPaperPerLove * f(z, self.rho, self.a, self.mu, self.half_length)


def profile_results(pairs: Sequence[Tuple[RunSpec, Run]], scale: Scale) -> List[ProfileResult]:
    """The stress profiles of the μ-scan runs at ℓ0 = cycle_ell0 with μ in profile_mu (seed 1
    of each), or of every long run when the scan has none of them."""
    wanted = {round(m, kMuDecimals) for m in scale.profile_mu}
    chosen = [
        (s, r) for s, r in pairs
        if s.kind == "scan" and s.ell0 == scale.cycle_ell0 and s.a == 1.0
        and round(s.mu, kMuDecimals) in wanted and s.seed == min(scale.seeds)
    ]
    if not chosen:
        chosen = [(s, r) for s, r in pairs if s.kind == "long"]
    out = []
    for spec, run in sorted(chosen, key=lambda p: p[0].mu):
        if run.grid is None:
            continue
        keep = run.grid.t >= spec.t_start
        if not np.any(keep):
            continue
        row = -run.grid.zz[keep].mean(axis=2)  # (T, nz): −σ_zz averaged across the channel
        avgs = [timeseries.block_average(row[:, k]) for k in range(row.shape[1])]
        out.append(
            ProfileResult(
                spec.name, spec.mu, spec.a, run.grid.z, np.array([a.mean for a in avgs]),
                np.array([a.stderr for a in avgs]), mass_density(run, window(run, spec)),
                0.5 * float(run.params["Lz"]),
            )
        )
    return out


# --------------------------------------------------------------------------------------------
# Q against stress (the samples of the long runs)


@dataclass(frozen=True)
class ScatterSet:
    """Q against the channel stress σ_xx^paper, σ_zz^paper at one μ: the samples in the windows
    of its long runs, pooled and thinned to about ``max_points``."""

    mu: float
    q: np.ndarray
    sigma_xx: np.ndarray
    sigma_zz: np.ndarray


def scatter_sets(pairs: Sequence[Tuple[RunSpec, Run]], max_points: int = 4000) -> List[ScatterSet]:
    out = []
    for mu, members in _long_groups(pairs).items():
        q, sxx, szz = [], [], []
        for spec, run in members:
            keep = window(run, spec)
            q.append(run["Q"][keep])
            sxx.append(run["sigma_paper_xx"][keep])
            szz.append(run["sigma_paper_zz"][keep])
        q, sxx, szz = np.concatenate(q), np.concatenate(sxx), np.concatenate(szz)
        stride = max(1, q.size // max_points)
        out.append(ScatterSet(mu, q[::stride], sxx[::stride], szz[::stride]))
    return out
