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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from ltlx.eval.stats import Interval, bootstrap_ci, mean_ci, wilson_ci

__all__ = ["METRICS", "compare_table", "default_budgets", "learning_curve", "per_run", "summary_table"]

METRICS: dict[str, str] = {
    "success_rate": "success",
    "violation_rate": "violation",
    "discounted_return": "discounted_return",
}
"""Metric name → the episode column it averages."""

METRIC_LABELS: dict[str, str] = {
    "success_rate": "success rate",
    "violation_rate": "violation rate",
    "discounted_return": "discounted return",
}


METRIC_RANGES: dict[str, tuple[float, float]] = {
    "success_rate": (0.0, 1.0),
    "violation_rate": (0.0, 1.0),
    "discounted_return": (-1.0, 1.0),
}
"""Where each metric can lie: a Student-t interval over a few runs is cut to it (R is +1/−1/0)."""


def _clipped(ci: Interval, low: float, high: float) -> Interval:
    return Interval(ci.estimate, max(ci.low, low), min(ci.high, high), ci.n)


def _metric_column(metric: str) -> str:
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r} (known: {', '.join(METRICS)})")
    return METRICS[metric]


def per_run(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (method, run, seed, env_step): episodes and the mean of every metric."""
    grouped = df.groupby(["method", "run", "seed", "env_step"], sort=True)
    out = grouped.agg(
        episodes=("episode", "size"),
        success_rate=("success", "mean"),
        violation_rate=("violation", "mean"),
        discounted_return=("discounted_return", "mean"),
    )
    return out.reset_index()


def learning_curve(
    df: pd.DataFrame, metric: str, *, confidence: float = 0.95, resamples: int = 2000, seed: int = 0
) -> pd.DataFrame:
    """Columns method, env_step, mean, low, high, runs, episodes; sorted by method, env_step."""
    column = _metric_column(metric)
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
    }


def summary_table(df: pd.DataFrame, *, confidence: float = 0.95) -> pd.DataFrame:
    """Per task (in order of first appearance) and a final "overall" row, over episodes."""
    rows = [_summary_row(str(task), group, confidence) for task, group in df.groupby("task", sort=False)]
    rows.append(_summary_row("overall", df, confidence))
    return pd.DataFrame(rows)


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
            for metric, column in METRICS.items():
                if len(runs) >= 2:
                    ci = _clipped(mean_ci(runs[metric].to_numpy(dtype=float), confidence), *METRIC_RANGES[metric])
                elif metric == "discounted_return":
                    ci = mean_ci(matched[column].to_numpy(dtype=float), confidence)
                else:
                    ci = _rate(matched[column], confidence)
                rec[metric], rec[f"{metric}_low"], rec[f"{metric}_high"] = ci.estimate, ci.low, ci.high
            rec["steps_to_threshold"] = _steps_to_threshold(group, budget, threshold)
            records.append(rec)
    columns = ["method", "budget", "evaluated_at", "runs", "episodes"]
    for metric in METRICS:
        columns += [metric, f"{metric}_low", f"{metric}_high"]
    columns.append("steps_to_threshold")
    return pd.DataFrame(records, columns=columns)
