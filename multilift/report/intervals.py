"""95 % intervals over seeds for the verdict rows and the convergence column (numpy + scipy).

A seed is the unit of replication: a trained policy. Repetitions of one policy's evaluation
differ only in their noise, so intervals are over per-seed means, paired by seed where both
cells have it (docs/metrics.md, "Verdicts"). With fewer than 2 seeds in a cell, only a
bootstrap over seed x repetition is left, which measures the evaluation noise, not the spread
of training. A rate (crashes: 0 or 1 per repetition) whose seeds agree exactly, as 0 crashes in
every seed, has a t-interval of no width; `widened` extends such an interval to Newcombe's
score interval of the two cells' pooled repetitions (`rate_difference`), which counts what a
finite number of flights cannot rule out.
"""

import dataclasses
import math

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0  # fixed: `make report` writes the same numbers every time

PAIRED, WELCH, ONE_SAMPLE, BOOTSTRAP, NONE = (
    "paired t", "Welch t", "t", "bootstrap seed x repetition", "none")
NEWCOMBE = "Newcombe score, repetitions pooled"
BOOTSTRAP_MEDIANS = "bootstrap of medians"


@dataclasses.dataclass(frozen=True)
class Interval:
    """A point estimate, its 95 % interval (NaN bounds: none), what went in and how."""

    estimate: float
    low: float = math.nan
    high: float = math.nan
    n: str = ""  # in words: "3 seed pairs", "2 + 3 seeds", "1 + 1 seeds x 10 + 10 repetitions"
    method: str = NONE
    count: int = 0  # seeds (one sample), seed pairs, or the smaller cell's seeds

    @property
    def bounded(self) -> bool:
        return not (math.isnan(self.low) or math.isnan(self.high))

    def text(self, digits: int, scale: float = 1.0, signed: bool = True) -> str:
        """`-0.08 [-0.12, -0.03]` (a difference; `signed=False` for a mean: `0.45 [0.42,
        0.49]`); the estimate alone without an interval; `—` without data."""
        if math.isnan(self.estimate):
            return "—"
        sign = "+" if signed else ""
        point = f"{self.estimate * scale:{sign}.{digits}f}"
        if not self.bounded:
            return point
        return (f"{point} [{self.low * scale:{sign}.{digits}f}, "
                f"{self.high * scale:{sign}.{digits}f}]")


def _t(dof: float) -> float:
    return float(stats.t.ppf(0.5 + CONFIDENCE / 2, dof))


def t_interval(values) -> Interval:
    """Mean of values [S] ± t(0.975, S - 1) s / sqrt(S), s the sample std (ddof 1)."""
    x = np.asarray(values, float)
    x = x[~np.isnan(x)]
    if x.size == 0:
        return Interval(math.nan, n="0 seeds")
    mean = float(x.mean())
    if x.size < 2:
        return Interval(mean, n="1 seed", count=1)
    half = _t(x.size - 1) * float(x.std(ddof=1)) / math.sqrt(x.size)
    return Interval(mean, mean - half, mean + half, f"{x.size} seeds", ONE_SAMPLE, x.size)


def welch_interval(a, b) -> Interval:
    """mean(a) - mean(b) of two unpaired samples [Sa], [Sb] (Sa, Sb >= 2), Welch's dof."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    diff = float(a.mean() - b.mean())
    n = f"{a.size} + {b.size} seeds"
    count = min(a.size, b.size)
    if va + vb == 0:
        return Interval(diff, diff, diff, n, WELCH, count)
    dof = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = _t(dof) * math.sqrt(va + vb)
    return Interval(diff, diff - half, diff + half, n, WELCH, count)


def _bootstrap_means(per_seed: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """[BOOTSTRAP_RESAMPLES] means of resampled seeds, each the mean of resampled repetitions."""
    draws = np.stack([rng.choice(reps, (BOOTSTRAP_RESAMPLES, reps.size)).mean(1)
                      for reps in per_seed])  # [S, B]
    pick = rng.integers(0, len(per_seed), (BOOTSTRAP_RESAMPLES, len(per_seed)))  # [B, S]
    return draws[pick, np.arange(BOOTSTRAP_RESAMPLES)[:, None]].mean(1)


def _percentiles(draws: np.ndarray) -> tuple[float, float]:
    """The central CONFIDENCE percentile interval of bootstrap draws."""
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(draws, [tail, 100 - tail])
    return float(low), float(high)


def median_difference(a, b) -> Interval:
    """median(a) - median(b) of two independent samples (the control-step times of two team
    sizes), with the percentile interval of BOOTSTRAP_RESAMPLES resamples of each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    low, high = _percentiles(np.median(rng.choice(a, (BOOTSTRAP_RESAMPLES, a.size)), axis=1)
                             - np.median(rng.choice(b, (BOOTSTRAP_RESAMPLES, b.size)), axis=1))
    return Interval(float(np.median(a) - np.median(b)), low, high,
                    f"{a.size} + {b.size} samples", BOOTSTRAP_MEDIANS, min(a.size, b.size))


def bootstrap_difference(reps_a: list, reps_b: list) -> Interval:
    """Mean over seeds of per-seed repetition means, cell a minus cell b, with the percentile
    interval of BOOTSTRAP_RESAMPLES hierarchical resamples (seeds, then each seed's repetitions).

    Args:
      reps_a, reps_b: per seed, the array [R_s] of that seed's repetition values (no NaN).
    """
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    a = [np.asarray(r, float) for r in reps_a]
    b = [np.asarray(r, float) for r in reps_b]
    diff = float(np.mean([r.mean() for r in a]) - np.mean([r.mean() for r in b]))
    low, high = _percentiles(_bootstrap_means(a, rng) - _bootstrap_means(b, rng))
    n = (f"{len(a)} + {len(b)} seeds x {'/'.join(str(r.size) for r in a)} + "
         f"{'/'.join(str(r.size) for r in b)} repetitions")
    return Interval(diff, float(low), float(high), n, BOOTSTRAP, min(len(a), len(b)))


def seed_difference(a: dict, b: dict, reps_a: dict | None = None,
                    reps_b: dict | None = None) -> Interval:
    """Cell a minus cell b from per-seed values {seed: value}.

    Paired t over the seeds both cells have, if there are 2 or more; else Welch t if each cell
    has 2 or more seeds; else, given per-seed repetition values {seed: [R]}, a bootstrap over
    seed x repetition; else the difference of the means alone.
    """
    common = sorted(set(a) & set(b))
    if len(common) >= 2:
        paired = t_interval([a[s] - b[s] for s in common])
        return dataclasses.replace(paired, n=f"{len(common)} seed pairs", method=PAIRED)
    if len(a) >= 2 and len(b) >= 2:
        return welch_interval(list(a.values()), list(b.values()))
    if not a or not b:
        return Interval(math.nan, n=f"{len(a)} + {len(b)} seeds")
    if reps_a and reps_b:
        return bootstrap_difference([reps_a[s] for s in sorted(a)], [reps_b[s] for s in sorted(b)])
    return Interval(float(np.mean(list(a.values())) - np.mean(list(b.values()))),
                    n=f"{len(a)} + {len(b)} seeds", count=min(len(a), len(b)))


def wilson(successes: int, trials: int) -> tuple[float, float]:
    """Wilson's score interval (95 %) of a proportion successes / trials."""
    z = _z()
    p, n = successes / trials, trials
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def _z() -> float:
    return float(stats.norm.ppf(0.5 + CONFIDENCE / 2))


def rate_difference(x_a: int, n_a: int, x_b: int, n_b: int) -> Interval:
    """Rate a minus rate b (x of n repetitions each) with Newcombe's hybrid score interval
    (his method 10: the Wilson intervals of both rates combined), repetitions pooled over
    seeds as if independent."""
    p_a, p_b = x_a / n_a, x_b / n_b
    (low_a, high_a), (low_b, high_b) = wilson(x_a, n_a), wilson(x_b, n_b)
    d = p_a - p_b
    return Interval(d, max(-1.0, d - math.hypot(p_a - low_a, high_b - p_b)),
                    min(1.0, d + math.hypot(high_a - p_a, p_b - low_b)),
                    f"{x_a}/{n_a} - {x_b}/{n_b} repetitions", NEWCOMBE)


POSSIBLE = "cut to the possible range"


def clipped(interval: Interval, low: float, high: float) -> Interval:
    """`interval` with bounds cut to [low, high], the values the quantity can take (a
    difference of two rates: [-1, 1]; a t-interval of 3 seeds that disagree can reach past
    them); its method says so where it cut a bound."""
    if not interval.bounded or (interval.low >= low and interval.high <= high):
        return interval
    return dataclasses.replace(interval, low=max(interval.low, low),
                               high=min(interval.high, high),
                               method=f"{interval.method}, {POSSIBLE}")


def widened(interval: Interval, other: Interval) -> Interval:
    """`interval` with bounds widened to contain `other`'s (its estimate, n and count kept);
    its method names the widening where it changed a bound."""
    if not (interval.bounded and other.bounded):
        return interval
    low, high = min(interval.low, other.low), max(interval.high, other.high)
    if (low, high) == (interval.low, interval.high):
        return interval
    return dataclasses.replace(interval, low=low, high=high,
                               method=f"{interval.method}, widened to {other.method}")
