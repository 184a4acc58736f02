"""Transient removal and time averages with block-averaging errors (MODEL.md §7, §9).

The observables of MODEL.md §8 are sampled every Δt_s = 0.1 while their correlation times are
tens to hundreds of time units, so the naive error σ/√n of a time average is too small by a
factor √(2 τ_int/Δt_s) that can exceed 10. Block averaging (Flyvbjerg & Petersen,
J. Chem. Phys. 91, 461 (1989)) estimates the error without knowing τ_int: average neighbouring
pairs repeatedly; the naive error of the block means rises with the block size until blocks are
longer than the correlation time, then stays on a plateau whose height is the true error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Levels with fewer blocks than this are too noisy to judge a plateau: the relative error of a
# level's error estimate is 1/√(2(n_blocks − 1)), i.e. 13 % at 32 blocks. Lower it only for short
# series, knowing the error bar then carries a ~20 % uncertainty of its own.
kDefaultMinBlocks = 32
# A level is on the plateau when no longer block size exceeds it by more than this many of its
# own standard errors. Calibrated on AR(1) series of 2^18 samples with correlation times of 1–100
# samples (40 seeds each): at 1.5 the chosen error lies within −17 %…+13 % of the exact one, mean
# −6 %…0 %; at 1.0 it is unbiased but now and then takes the noisiest, longest level (+33 %); at
# 2.0 it settles too early when the correlation time is long (mean −8 % at 100 samples).
kPlateauSigmas = 1.5


@dataclass(frozen=True)
class BlockAverage:
    """A time average and its block-averaging standard error.

    mean:        average of all samples used.
    stderr:      standard error of ``mean`` at the chosen block size.
    block_size:  chosen block length, in samples.
    n_samples:   number of samples averaged.
    converged:   True when a plateau was found below the largest usable block size, i.e. at
                 least one longer block size confirms the plateau (whatever the rule). False
                 means the series is too short for its correlation time and ``stderr`` is
                 likely a lower bound.
    block_sizes, stderrs, stderr_errors: the whole Flyvbjerg–Petersen curve (levels with at
                 least ``min_blocks`` blocks), for plotting and inspection.
    """

    mean: float
    stderr: float
    block_size: int
    n_samples: int
    converged: bool
    block_sizes: np.ndarray
    stderrs: np.ndarray
    stderr_errors: np.ndarray


def drop_transient(t, *series, t0: float):
    """Drop the samples with t < t0 (the filling transient, MODEL.md §7: default t0 = 200/a).

    Returns ``(t_kept, *series_kept)`` as numpy arrays; samples at exactly t0 are kept.
    """
    t = np.asarray(t, dtype=float)
    keep = t >= t0
    kept = [t[keep]]
    for i, s in enumerate(series):
        s = np.asarray(s)
        if s.shape[0] != t.shape[0]:
            raise ValueError(
                f"drop_transient: series #{i} has {s.shape[0]} samples but t has {t.shape[0]}; "
                "pass series sampled at the times t"
            )
        kept.append(s[keep])
    return tuple(kept)


def blocking_curve(x, min_blocks: int = kDefaultMinBlocks):
    """The Flyvbjerg–Petersen curve of a 1-D series.

    Level k averages blocks of 2^k samples (a trailing odd sample is dropped at each halving,
    as in the paper). At each level with n_b ≥ ``min_blocks`` blocks the error of the mean is
    s_k = sqrt(var_b / (n_b − 1)), var_b the (1/n_b) variance of the block means, with its own
    error s_k / sqrt(2 (n_b − 1)).

    Returns ``(block_sizes, stderrs, stderr_errors)``; empty arrays when even level 0 has fewer
    than ``min_blocks`` samples.
    """
    blocks = np.asarray(x, dtype=float).ravel()
    if min_blocks < 2:
        raise ValueError(f"blocking_curve: min_blocks must be >= 2 (got {min_blocks})")
    sizes, errs, err_errs = [], [], []
    size = 1
    while blocks.size >= min_blocks:
        n_b = blocks.size
        s = np.sqrt(np.var(blocks) / (n_b - 1))
        sizes.append(size)
        errs.append(s)
        err_errs.append(s / np.sqrt(2.0 * (n_b - 1)))
        n_pairs = n_b // 2
        blocks = 0.5 * (blocks[0 : 2 * n_pairs : 2] + blocks[1 : 2 * n_pairs : 2])
        size *= 2
    return np.array(sizes, dtype=int), np.array(errs), np.array(err_errs)


def _plateau_level(stderrs: np.ndarray, stderr_errors: np.ndarray) -> int:
    """Smallest level k whose error is not exceeded by any longer block size j > k by more than
    ``kPlateauSigmas`` of that level's own uncertainty: s_j ≤ s_k + 1.5 δs_j for all j > k.

    Below the plateau s_k still rises by more than the noise of the longer levels; on it the
    longer levels only scatter. The last level always qualifies (nothing longer to contradict
    it); picking it means no plateau was seen.
    """
    n = stderrs.size
    for k in range(n):
        later = slice(k + 1, n)
        if np.all(stderrs[later] <= stderrs[k] + kPlateauSigmas * stderr_errors[later]):
            return k
    return n - 1  # unreachable: the loop always returns at k = n − 1


def block_average(x, min_blocks: int = kDefaultMinBlocks, rule: str = "plateau") -> BlockAverage:
    """Mean of a correlated series with its Flyvbjerg–Petersen block-averaging error.

    rule:
      "plateau" (default): the smallest block size on the plateau (see ``_plateau_level``).
      "max":     the largest error over all levels with ≥ ``min_blocks`` blocks — conservative,
                 biased upwards, since the noisiest (longest) levels can only raise a maximum.

    A series shorter than ``min_blocks`` gets the naive error σ/√(n−1) with converged=False
    (NaN for n < 2).
    """
    x = np.asarray(x, dtype=float).ravel()
    n = x.size
    if n == 0:
        raise ValueError("block_average: empty series (check the window and the transient t0)")
    if rule not in ("plateau", "max"):
        raise ValueError(f"block_average: rule must be 'plateau' or 'max' (got {rule!r})")
    mean = float(np.mean(x))
    sizes, errs, err_errs = blocking_curve(x, min_blocks)
    if sizes.size == 0:
        naive = float(np.sqrt(np.var(x) / (n - 1))) if n >= 2 else float("nan")
        return BlockAverage(mean, naive, 1, n, False, sizes, errs, err_errs)
    plateau = _plateau_level(errs, err_errs)
    k = plateau if rule == "plateau" else int(np.argmax(errs))
    converged = plateau < sizes.size - 1
    return BlockAverage(mean, float(errs[k]), int(sizes[k]), n, converged, sizes, errs, err_errs)


def time_average(
    t,
    x,
    t_start: float = -np.inf,
    t_end: float = np.inf,
    min_blocks: int = kDefaultMinBlocks,
    rule: str = "plateau",
) -> BlockAverage:
    """Block-averaged time average of x over the window t_start ≤ t < t_end (MODEL.md §9).

    Assumes uniform sampling inside the window (the engine samples every Δt_s); each sample has
    equal weight.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(
            f"time_average: t and x must be 1-D of equal length (got {t.shape} and {x.shape})"
        )
    window = (t >= t_start) & (t < t_end)
    if not np.any(window):
        raise ValueError(
            f"time_average: no samples in [{t_start}, {t_end}); the series spans "
            f"[{t.min() if t.size else 'n/a'}, {t.max() if t.size else 'n/a'}]"
        )
    return block_average(x[window], min_blocks=min_blocks, rule=rule)
