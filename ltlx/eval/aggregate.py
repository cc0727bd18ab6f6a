"""From episode rows (the eval CSV schema) to learning curves, summaries and comparison tables.

All functions take and return pandas DataFrames and do no I/O. The unit of replication is the
*run* (one training seed): Figure 3 averages over 5 seeds, so curves and comparison tables first
average the episodes of each run at each env step, then average runs.

- `learning_curve`: per method and env step, the mean over runs with a percentile-bootstrap band
  over runs; with a single run at a point, the band bootstraps that run's episodes instead.
- `summary_table`: per task and overall, rates with Wilson intervals and the discounted return
  with a Student-t interval, over episodes (one evaluation).
- `compare_table`: methods side by side at matched env-step budgets (each run's latest evaluation
  at or below the budget) and the env steps each method needs to reach a success-rate threshold.

Infinite-horizon episodes (rows with `accepting_visits`) add the metric `accepting_visits`, the
mean accepting visits per episode (DeepLTL's infinite-horizon score), with a Student-t interval;
their `violation_rate` is the rate of rejecting sinks. Tables built from co-safe rows only have
exactly the columns they had before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from ltlx.eval.stats import Interval, bootstrap_ci, mean_ci, welch_test, wilson_ci

__all__ = ["METRICS", "compare_table", "default_budgets", "has_visits", "learning_curve", "per_run", "summary_table"]

METRICS: dict[str, str] = {
    "success_rate": "success",
    "violation_rate": "violation",
    "discounted_return": "discounted_return",
    "accepting_visits": "accepting_visits",
}
"""Metric name → the episode column it averages (`accepting_visits`: infinite-horizon rows only)."""

METRIC_LABELS: dict[str, str] = {
    "success_rate": "success rate",
    "violation_rate": "violation rate",
    "discounted_return": "discounted return",
    "accepting_visits": "accepting visits per episode",
}


METRIC_RANGES: dict[str, tuple[float, float]] = {
    "success_rate": (0.0, 1.0),
    "violation_rate": (0.0, 1.0),
    "discounted_return": (-1.0, 1.0),
    "accepting_visits": (0.0, math.inf),
}
"""Where each metric can lie: a Student-t interval over a few runs is cut to it (R is +1/−1/0)."""


def _clipped(ci: Interval, low: float, high: float) -> Interval:
    return Interval(ci.estimate, max(ci.low, low), min(ci.high, high), ci.n)


def _metric_column(metric: str) -> str:
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r} (known: {', '.join(METRICS)})")
    return METRICS[metric]


def has_visits(df: pd.DataFrame) -> bool:
    """Some rows are infinite-horizon episodes (their accepting_visits is set)."""
    return "accepting_visits" in df.columns and bool(df["accepting_visits"].notna().any())


def _metrics_of(df: pd.DataFrame) -> dict[str, str]:
    return METRICS if has_visits(df) else {m: c for m, c in METRICS.items() if m != "accepting_visits"}


def per_run(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (method, run, seed, env_step): episodes and the mean of every metric
    (accepting_visits over the infinite-horizon episodes, where there are any)."""
    grouped = df.groupby(["method", "run", "seed", "env_step"], sort=True)
    columns = {
        "episodes": ("episode", "size"),
        "success_rate": ("success", "mean"),
        "violation_rate": ("violation", "mean"),
        "discounted_return": ("discounted_return", "mean"),
    }
    if has_visits(df):
        df = df.assign(accepting_visits=df["accepting_visits"].astype("Float64"))
        grouped = df.groupby(["method", "run", "seed", "env_step"], sort=True)
        columns["accepting_visits"] = ("accepting_visits", "mean")
    out = grouped.agg(**columns).reset_index()
    if "accepting_visits" in out.columns:
        out["accepting_visits"] = out["accepting_visits"].astype(float)
    return out


def learning_curve(
    df: pd.DataFrame, metric: str, *, confidence: float = 0.95, resamples: int = 2000, seed: int = 0
) -> pd.DataFrame:
    """Columns method, env_step, mean, low, high, runs, episodes; sorted by method, env_step."""
    column = _metric_column(metric)
    if metric == "accepting_visits":
        if not has_visits(df):
            raise ValueError("metric 'accepting_visits' needs infinite-horizon episodes (none in these rows)")
        df = df[df["accepting_visits"].notna()].assign(accepting_visits=lambda d: d["accepting_visits"].astype(float))
    runs = per_run(df)
    records = []
    for (method, step), group in runs.groupby(["method", "env_step"], sort=True):
        if len(group) >= 2:
            ci = bootstrap_ci(group[metric].to_numpy(), confidence, resamples=resamples, seed=seed)
        else:
            episodes = df[(df["method"] == method) & (df["env_step"] == step)][column].astype(float)
            ci = bootstrap_ci(episodes.to_numpy(), confidence, resamples=resamples, seed=seed)
            ci = Interval(float(group[metric].iloc[0]), ci.low, ci.high, 1)
        records.append(
            {
                "method": method,
                "env_step": int(step),
                "mean": ci.estimate,
                "low": ci.low,
                "high": ci.high,
                "runs": len(group),
                "episodes": int(group["episodes"].sum()),
            }
        )
    return pd.DataFrame(records, columns=["method", "env_step", "mean", "low", "high", "runs", "episodes"])


def _rate(values: pd.Series, confidence: float) -> Interval:
    v = values.astype(bool)
    return wilson_ci(int(v.sum()), int(v.size), confidence)


def _summary_row(name: str, group: pd.DataFrame, confidence: float) -> dict[str, Any]:
    sr = _rate(group["success"], confidence)
    vr = _rate(group["violation"], confidence)
    dr = mean_ci(group["discounted_return"].to_numpy(dtype=float), confidence)
    won = group[group["success"].astype(bool)]["steps"]
    extra: dict[str, Any] = {}
    if has_visits(group):
        visits = _clipped(mean_ci(group["accepting_visits"].dropna().to_numpy(dtype=float), confidence), *METRIC_RANGES["accepting_visits"])
        extra = {"accepting_visits": visits.estimate, "visits_low": visits.low, "visits_high": visits.high}
    return {
        "task": name,
        "episodes": int(len(group)),
        "success_rate": sr.estimate,
        "success_low": sr.low,
        "success_high": sr.high,
        "violation_rate": vr.estimate,
        "violation_low": vr.low,
        "violation_high": vr.high,
        "discounted_return": dr.estimate,
        "return_low": dr.low,
        "return_high": dr.high,
        "mean_steps_success": float(won.mean()) if len(won) else math.nan,
    } | extra


def summary_table(df: pd.DataFrame, *, confidence: float = 0.95) -> pd.DataFrame:
    """Per task (in order of first appearance) and a final "overall" row, over episodes.
    With infinite-horizon rows, also accepting_visits, visits_low, visits_high (NaN for co-safe tasks)."""
    rows = [_summary_row(str(task), group, confidence) for task, group in df.groupby("task", sort=False)]
    rows.append(_summary_row("overall", df, confidence))
    table = pd.DataFrame(rows)
    if has_visits(df):
        for column in ("accepting_visits", "visits_low", "visits_high"):
            if column not in table.columns:
                table[column] = math.nan
        table[["accepting_visits", "visits_low", "visits_high"]] = table[["accepting_visits", "visits_low", "visits_high"]].astype(float)
    return table


def default_budgets(df: pd.DataFrame) -> list[int]:
    """The largest env-step budget every trained method reached (methods evaluated only at step 0,
    the scripted ones, do not constrain it); [0] if no method was trained."""
    trained = df[df["env_step"] > 0]
    if trained.empty:
        return [0]
    return [int(trained.groupby("method")["env_step"].max().min())]


def _matched(df: pd.DataFrame, budget: int) -> pd.DataFrame:
    """Each run's episodes of its latest evaluation at env_step <= budget."""
    eligible = df[df["env_step"] <= budget]
    if eligible.empty:
        return eligible
    latest = eligible.groupby("run")["env_step"].transform("max")
    return eligible[eligible["env_step"] == latest]


def _steps_to_threshold(df: pd.DataFrame, budget: int, threshold: float) -> float:
    runs = per_run(df[df["env_step"] <= budget])
    curve = runs.groupby("env_step")["success_rate"].mean().sort_index()
    reached = curve[curve >= threshold]
    return float(reached.index[0]) if len(reached) else math.nan


def compare_table(
    df: pd.DataFrame,
    budgets: Sequence[int] | None = None,
    *,
    threshold: float = 0.8,
    confidence: float = 0.95,
) -> pd.DataFrame:
    """Methods side by side at matched budgets.

    Columns: method, budget, evaluated_at (env steps actually evaluated, "min–max" over runs),
    runs, episodes, success_rate/low/high, violation_rate/low/high, discounted_return/low/high,
    steps_to_threshold (first evaluated env step, up to the budget, at which the mean success rate
    over runs reaches `threshold`; NaN if never). Intervals are Student-t over runs with >= 2 runs
    (cut to the metric's range, `METRIC_RANGES`), else over that run's episodes (Wilson for rates).
    """
    budgets = list(budgets) if budgets is not None else default_budgets(df)
    metrics = _metrics_of(df)
    records = []
    for budget in budgets:
        for method, group in df.groupby("method", sort=True):
            matched = _matched(group, budget)
            if matched.empty:
                continue
            runs = per_run(matched)
            rec: dict[str, Any] = {"method": method, "budget": int(budget)}
            lo, hi = int(matched["env_step"].min()), int(matched["env_step"].max())
            rec["evaluated_at"] = f"{lo}" if lo == hi else f"{lo}–{hi}"
            rec["runs"] = int(len(runs))
            rec["episodes"] = int(len(matched))
            for metric, column in metrics.items():
                if metric == "accepting_visits" and runs[metric].isna().all():
                    ci = Interval(math.nan, math.nan, math.nan, 0)
                elif len(runs) >= 2:
                    ci = _clipped(mean_ci(runs[metric].dropna().to_numpy(dtype=float), confidence), *METRIC_RANGES[metric])
                elif metric == "discounted_return":
                    ci = mean_ci(matched[column].to_numpy(dtype=float), confidence)
                elif metric == "accepting_visits":
                    ci = _clipped(mean_ci(matched[column].dropna().to_numpy(dtype=float), confidence), *METRIC_RANGES[metric])
                else:
                    ci = _rate(matched[column], confidence)
                rec[metric], rec[f"{metric}_low"], rec[f"{metric}_high"] = ci.estimate, ci.low, ci.high
            rec["steps_to_threshold"] = _steps_to_threshold(group, budget, threshold)
            records.append(rec)
    columns = ["method", "budget", "evaluated_at", "runs", "episodes"]
    for metric in metrics:
        columns += [metric, f"{metric}_low", f"{metric}_high"]
    columns.append("steps_to_threshold")
    return pd.DataFrame(records, columns=columns)


def significance_table(df: pd.DataFrame, reference: str, budget: int | None = None) -> pd.DataFrame:
    """Each other method's final success rate over its runs (seeds) against `reference`'s at a
    matched budget (default: the largest every method reached), by Welch's t-test: columns method,
    reference, budget, runs, reference_runs, success_rate, reference_success_rate, difference
    (method − reference), t, df, p_value, hedges_g. Methods with fewer than two runs on either side
    get NaN statistics (one seed cannot be tested)."""
    if reference not in set(df["method"]):
        raise ValueError(f"reference method {reference!r} is not among {sorted(set(df['method']))}")
    budget = int(default_budgets(df)[-1]) if budget is None else int(budget)
    rates = {
        method: per_run(_matched(group, budget))["success_rate"].to_numpy(dtype=float)
        for method, group in df.groupby("method", sort=True)
    }
    base = rates[reference]
    records = []
    for method, values in rates.items():
        if method == reference or len(values) == 0:
            continue
        rec: dict[str, Any] = {"method": method, "reference": reference, "budget": budget, "runs": len(values),
                               "reference_runs": len(base), "success_rate": float(values.mean()),
                               "reference_success_rate": float(base.mean()) if len(base) else math.nan}  # fmt: skip
        if len(values) >= 2 and len(base) >= 2:
            test = welch_test(values, base)
            rec.update(difference=test.difference, t=test.t, df=test.df, p_value=test.p_value, hedges_g=test.hedges_g)
        else:
            rec.update(difference=rec["success_rate"] - rec["reference_success_rate"], t=math.nan, df=math.nan,
                       p_value=math.nan, hedges_g=math.nan)  # fmt: skip
        records.append(rec)
    columns = ["method", "reference", "budget", "runs", "reference_runs", "success_rate", "reference_success_rate",
               "difference", "t", "df", "p_value", "hedges_g"]  # fmt: skip
    return pd.DataFrame(records, columns=columns)
