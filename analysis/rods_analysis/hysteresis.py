"""The hysteresis protocol: per-stage averages of a μ cycle, up and down branches (MODEL.md §9).

Protocol: from a filled channel at μ = 0.10 hold each μ for 1500 time units, step up by 0.05 to
0.80, then down to 0.10 — 29 stages. Each stage gives block-averaged means of the observables
after a settle time; a stage belongs to the up branch when μ was raised to reach it, to the down
branch when it was lowered (the first stage takes the direction of the first step). Stages of
the two branches with the same μ (rounded to 1e-9) are paired; the turning stage (μ = 0.80)
has no partner.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional

import numpy as np

from .correlations import Stage, constant_stages
from .timeseries import BlockAverage, block_average, kDefaultMinBlocks

kMuDecimals = 9  # μ values are matched after rounding to 1e-9 (see correlations.kMuTolerance)


@dataclass(frozen=True)
class StageAverage:
    """Block-averaged observables of one constant-μ stage.

    direction: +1 (up branch) or −1 (down branch); 0 for a lone stage (no step at all).
    t_start, t_end: first and last sample time used (after the settle time).
    averages: observable name → BlockAverage.
    """

    stage: Stage
    direction: int
    t_start: float
    t_end: float
    averages: Dict[str, BlockAverage]

    @property
    def mu(self) -> float:
        return self.stage.mu


@dataclass(frozen=True)
class HysteresisPair:
    """The up- and down-branch averages at one μ (either may be None)."""

    mu: float
    up: Optional[StageAverage]
    down: Optional[StageAverage]


def stage_averages(
    t,
    mu,
    series: Mapping[str, np.ndarray],
    settle_time: float = 0.0,
    min_blocks: int = kDefaultMinBlocks,
) -> List[StageAverage]:
    """Block-averaged means of each named series in every constant-μ stage.

    The samples with t < (first time of the stage) + settle_time are dropped. A stage with no
    sample left raises, naming the stage: settle_time is then longer than the stage.
    """
    t = np.asarray(t, dtype=float)
    mu = np.asarray(mu, dtype=float)
    if t.shape != mu.shape or t.ndim != 1:
        raise ValueError(
            f"stage_averages: t and mu must be 1-D of equal length (got {t.shape}, {mu.shape})"
        )
    columns = {}
    for name, x in series.items():
        x = np.asarray(x, dtype=float)
        if x.shape != t.shape:
            raise ValueError(
                f"stage_averages: series {name!r} has shape {x.shape}, t has {t.shape}"
            )
        columns[name] = x
    stages = constant_stages(mu)
    out = []
    for i, stage in enumerate(stages):
        if len(stages) == 1:
            direction = 0
        elif i == 0:
            direction = int(np.sign(stages[1].mu - stage.mu))
        else:
            direction = int(np.sign(stage.mu - stages[i - 1].mu))
        ts = t[stage.start : stage.stop]
        keep = ts >= ts[0] + settle_time
        if not np.any(keep):
            raise ValueError(
                f"stage_averages: stage μ={stage.mu} spans {ts[-1] - ts[0]} time units, shorter "
                f"than settle_time={settle_time}"
            )
        averages = {
            name: block_average(x[stage.start : stage.stop][keep], min_blocks=min_blocks)
            for name, x in columns.items()
        }
        used = ts[keep]
        out.append(StageAverage(stage, direction, float(used[0]), float(used[-1]), averages))
    return out


def pair_branches(stages: List[StageAverage]) -> List[HysteresisPair]:
    """Pair up- and down-branch stages by μ (rounded to 1e-9), sorted by μ.

    Raises if a μ occurs twice in one branch (several cycles: split the series per cycle).
    """
    up: Dict[float, StageAverage] = {}
    down: Dict[float, StageAverage] = {}
    for s in stages:
        branch = down if s.direction < 0 else up
        key = round(s.mu, kMuDecimals)
        if key in branch:
            which = "down" if s.direction < 0 else "up"
            raise ValueError(
                f"pair_branches: μ={key} occurs twice in the {which} branch; the series holds "
                "more than one cycle — split it per cycle first"
            )
        branch[key] = s
    keys = sorted(set(up) | set(down))
    return [HysteresisPair(k, up.get(k), down.get(k)) for k in keys]


def branch_table(pairs: List[HysteresisPair], name: str):
    """Arrays for plotting one observable: (mu, up_mean, up_err, down_mean, down_err).

    Missing branch entries are NaN.
    """
    def pick(s: Optional[StageAverage], field: str) -> float:
        if s is None:
            return float("nan")
        if name not in s.averages:
            raise KeyError(f"branch_table: no observable {name!r}; have {sorted(s.averages)}")
        return getattr(s.averages[name], field)

    mu = np.array([p.mu for p in pairs])
    up_mean = np.array([pick(p.up, "mean") for p in pairs])
    up_err = np.array([pick(p.up, "stderr") for p in pairs])
    down_mean = np.array([pick(p.down, "mean") for p in pairs])
    down_err = np.array([pick(p.down, "stderr") for p in pairs])
    return mu, up_mean, up_err, down_mean, down_err
