"""Evaluation statistics: discounted return, confidence intervals, bootstrap bands, IQM.

Everything here is a pure function of numbers (no files, no pandas), so it is unit-tested on
hand-made episodes. Conventions:

- **Discounted return** (spec zoneenv.md §5.3, LTL2Action / DeepLTL style): R · γ^(T−1), with
  R = +1 (success), −1 (violation), 0 (neither) and T the number of env steps of the episode. An
  episode decided by its first state (T = 0) is not discounted (γ^0). GCRL-LTL's own numbers use
  γ^T and count violations as 0; `discounted_return(..., convention="gcrl")` gives that value.
- **Rates** (success, violation): Wilson score interval, which stays inside [0, 1] and is not
  degenerate at 0 or 1 successes (a normal interval would claim zero width there).
- **Means** (discounted return, steps): Student-t interval on the sample standard deviation.
- **Curves**: percentile bootstrap of the mean (seeded, so a figure is reproducible).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from statistics import NormalDist

import numpy as np

__all__ = [
    "Interval",
    "bootstrap_ci",
    "discounted_return",
    "iqm",
    "mean_ci",
    "student_t_ppf",
    "wilson_ci",
]


@dataclass(frozen=True, slots=True)
class Interval:
    """A point estimate with a confidence interval [low, high] and the sample size it rests on."""

    estimate: float
    low: float
    high: float
    n: int

    def __str__(self) -> str:
        return f"{self.estimate:.3f} [{self.low:.3f}, {self.high:.3f}]"

    def within(self, low: float, high: float) -> Interval:
        """The interval cut to [low, high]: a rate's Student-t interval can pass 0 or 1, its value cannot."""
        return replace(self, low=max(self.low, low), high=min(self.high, high))


def discounted_return(success: bool, violation: bool, steps: int, gamma: float, *, convention: str = "l2a") -> float:
    """One episode's discounted return.

    convention "l2a" (default; LTL2Action and DeepLTL): R · γ^(T−1) with R = +1 / −1 / 0, and
    γ^0 when T = 0. "gcrl" (GCRL-LTL's exp.py): γ^T for successes, 0 otherwise.
    """
    if success and violation:
        raise ValueError("an episode cannot both succeed and violate")
    if steps < 0:
        raise ValueError(f"steps must be >= 0, got {steps}")
    if not 0.0 < gamma <= 1.0:
        raise ValueError(f"gamma must be in (0, 1], got {gamma}")
    if convention == "gcrl":
        return gamma**steps if success else 0.0
    if convention != "l2a":
        raise ValueError(f"unknown convention {convention!r} (known: l2a, gcrl)")
    reward = 1.0 if success else (-1.0 if violation else 0.0)
    return reward * gamma ** max(steps - 1, 0)


def wilson_ci(successes: int, n: int, confidence: float = 0.95) -> Interval:
    """Wilson score interval for a binomial rate; n = 0 gives NaNs."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends, no rounding residue
    high = 1.0 if successes == n else min(1.0, centre + half)
    return Interval(p, low, high, n)


def mean_ci(values: Sequence[float] | np.ndarray, confidence: float = 0.95) -> Interval:
    """Mean with a Student-t interval; one value gives a zero-width interval, none gives NaNs."""
    x = np.asarray(values, dtype=np.float64)
    n = int(x.size)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    mean = float(x.mean())
    if n == 1:
        return Interval(mean, mean, mean, 1)
    half = student_t_ppf(0.5 + confidence / 2, n - 1) * float(x.std(ddof=1)) / math.sqrt(n)
    return Interval(mean, mean - half, mean + half, n)


def bootstrap_ci(
    values: Sequence[float] | np.ndarray,
    confidence: float = 0.95,
    *,
    resamples: int = 2000,
    seed: int = 0,
    statistic: str = "mean",
) -> Interval:
    """Percentile bootstrap interval of the mean (or IQM) of `values`, with a seeded generator."""
    x = np.asarray(values, dtype=np.float64)
    n = int(x.size)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    stat = _STATISTICS[statistic]
    estimate = float(stat(x[None, :])[0])
    if n == 1:
        return Interval(estimate, estimate, estimate, 1)
    rng = np.random.default_rng(seed)
    samples = x[rng.integers(0, n, size=(resamples, n))]
    stats = stat(samples)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return Interval(estimate, float(low), float(high), n)


def iqm(values: Sequence[float] | np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50 % (Agarwal et al. 2021), with fractional
    weights at the quartile boundaries so it is defined for any n >= 1."""
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return math.nan
    return float(_iqm_rows(x[None, :])[0])


def _iqm_rows(rows: np.ndarray) -> np.ndarray:
    # Weight sorted sample k by the overlap of [k, k+1) with [n/4, 3n/4), normalised to n/2.
    n = rows.shape[1]
    k = np.arange(n)
    weights = np.clip(np.minimum(k + 1, 0.75 * n) - np.maximum(k, 0.25 * n), 0.0, 1.0)
    return np.sort(rows, axis=1) @ weights / weights.sum()


_STATISTICS = {"mean": lambda rows: rows.mean(axis=1), "iqm": _iqm_rows}


# Student's t quantile without scipy: the CDF through the regularised incomplete beta function
# (Lentz's continued fraction), inverted by bisection. Accurate to ~1e-10, plenty for intervals.


@dataclass(frozen=True, slots=True)
class WelchTest:
    """Welch's two-sample t-test of mean(a) against mean(b), with its effect size."""

    difference: float
    """mean(a) − mean(b)."""
    t: float
    df: float
    """Welch–Satterthwaite degrees of freedom."""
    p_value: float
    """Two-sided."""
    hedges_g: float
    """The difference over the pooled standard deviation, corrected for small samples."""


def welch_test(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> WelchTest:
    """Welch's t-test (unequal variances) for two independent samples of at least two values each,
    e.g. final success rates over the seeds of two methods. Two samples without any spread give
    t = ±inf and p = 0 when their means differ, t = 0 and p = 1 when they do not."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(x) < 2 or len(y) < 2:
        raise ValueError(f"Welch's test needs at least two values per sample, got {len(x)} and {len(y)}")
    nx, ny = len(x), len(y)
    vx, vy = float(x.var(ddof=1)), float(y.var(ddof=1))
    diff = float(x.mean() - y.mean())
    se2 = vx / nx + vy / ny
    pooled = math.sqrt(((nx - 1) * vx + (ny - 1) * vy) / (nx + ny - 2))
    correction = 1.0 - 3.0 / (4.0 * (nx + ny) - 9.0)
    if se2 == 0.0:
        t = 0.0 if diff == 0.0 else math.copysign(math.inf, diff)
        return WelchTest(diff, t, float(nx + ny - 2), 1.0 if diff == 0.0 else 0.0, t)
    t = diff / math.sqrt(se2)
    df = se2**2 / ((vx / nx) ** 2 / (nx - 1) + (vy / ny) ** 2 / (ny - 1)) if vx > 0 and vy > 0 else float(
        (ny - 1) if vx == 0 else (nx - 1)
    )
    p = min(1.0, 2.0 * (1.0 - _student_t_cdf(abs(t), df)))
    return WelchTest(diff, t, df, p, diff / pooled * correction)


@dataclass(frozen=True, slots=True)
class PairedTest:
    """Student's paired t-test of a against b, pair by pair (e.g. two settings run on the same seeds)."""

    difference: float
    """mean(a − b)."""
    low: float
    high: float
    """The difference's confidence interval (Student-t over the pairs)."""
    t: float
    df: float
    """Pairs − 1."""
    p_value: float
    """Two-sided."""


def paired_test(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, confidence: float = 0.95) -> PairedTest:
    """The paired t-test of a[i] − b[i] over at least two pairs. Pairs share what the two samples
    do not differ in (a seed's layouts, its random streams), so their differences vary less than two
    independent samples do: the test that fits an ablation run on the same seeds. Differences
    without any spread give t = ±inf and p = 0 when they are not all 0, t = 0 and p = 1 when they are."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or len(x) < 2:
        raise ValueError(f"the paired test needs two equally long samples of at least two pairs, got {x.shape} and {y.shape}")
    d = x - y
    interval = mean_ci(d, confidence)
    diff, sd, df = float(d.mean()), float(d.std(ddof=1)), float(len(d) - 1)
    if sd == 0.0:
        t = 0.0 if diff == 0.0 else math.copysign(math.inf, diff)
        return PairedTest(diff, interval.low, interval.high, t, df, 1.0 if diff == 0.0 else 0.0)
    t = diff / (sd / math.sqrt(len(d)))
    return PairedTest(diff, interval.low, interval.high, t, df, min(1.0, 2.0 * (1.0 - _student_t_cdf(abs(t), df))))


def _betacf(a: float, b: float, x: float) -> float:
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        for num in (m * (b - m) * x / ((a + m2 - 1) * (a + m2)), -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(log_front) * _betacf(a, b, x) / a
    return 1.0 - math.exp(log_front) * _betacf(b, a, 1.0 - x) / b


def _student_t_cdf(t: float, df: float) -> float:
    tail = 0.5 * _betainc(df / 2.0, 0.5, df / (df + t * t))
    return 1.0 - tail if t >= 0 else tail


def student_t_ppf(q: float, df: float) -> float:
    """Quantile of Student's t distribution with `df` degrees of freedom (q in (0, 1))."""
    if not 0.0 < q < 1.0:
        raise ValueError(f"q must be in (0, 1), got {q}")
    if df <= 0:
        raise ValueError(f"df must be > 0, got {df}")
    if q == 0.5:
        return 0.0
    if q < 0.5:
        return -student_t_ppf(1.0 - q, df)
    low, high = 0.0, 1.0
    while _student_t_cdf(high, df) < q:
        high *= 2.0
    for _ in range(200):
        mid = 0.5 * (low + high)
        if _student_t_cdf(mid, df) < q:
            low = mid
        else:
            high = mid
        if high - low < 1e-12 * max(1.0, high):
            break
    return 0.5 * (low + high)
