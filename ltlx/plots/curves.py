"""Learning curves in the style of the paper's Figures 3 and 4: pure functions DataFrame → Figure.

Input: episode rows in the eval CSV schema (`ltlx.eval.results_csv.COLUMNS`), e.g. from
`read_eval_csvs`. Aggregation is `ltlx.eval.aggregate.learning_curve`: per method and env step,
the mean over runs (seeds) with a 95 % percentile-bootstrap band.

- `plot_learning_curves` (Figure 3): one panel per metric, success rate and discounted return by
  default; x = env steps, one line per method (its label is the method name), band shaded.
  Methods evaluated only at env step 0 (random, oracle) are dashed horizontal reference levels
  when other methods have curves.
- `plot_minigrid_figure` (Figure 4): an optional rendering of the environment beside the success
  rate curve.
- Infinite-horizon suites plot `accepting_visits` (mean accepting visits per episode; its axis
  starts at 0 and follows the data) and `violation_rate` (rejecting sinks) instead
  (`default_metrics`).

Nothing here reads or writes files; the CLI saves the figure.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg", force=False)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ltlx.eval.aggregate import METRIC_LABELS, learning_curve  # noqa: E402

__all__ = ["band_caption", "default_metrics", "method_colours", "plot_learning_curves", "plot_minigrid_figure"]

_RATE_LIMITS = (-0.02, 1.02)
"""Rates keep their full range, so curves of different figures compare at a glance."""

_MIN_RETURN_SPAN = 0.1
"""The discounted return's axis follows the data (a fixed [−1, 1] flattens typical curves near 0.6),
but never narrower than this, so noise does not look like a trend."""


def _return_limits(values: np.ndarray) -> tuple[float, float]:
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    pad = max(0.08 * (high - low), (_MIN_RETURN_SPAN - (high - low)) / 2, 0.0)
    return max(-1.02, low - pad), min(1.02, high + pad)


def default_metrics(df: pd.DataFrame) -> tuple[str, ...]:
    """Figure 3's panels; for infinite-horizon rows, accepting visits and the rejecting-sink rate."""
    if "accepting_visits" in df.columns and bool(df["accepting_visits"].notna().any()):
        return ("accepting_visits", "violation_rate")
    return ("success_rate", "discounted_return")


def method_colours(methods: Sequence[str]) -> dict[str, tuple[float, float, float, float]]:
    """A stable colour per method (sorted order through matplotlib's tab10)."""
    cmap = matplotlib.colormaps["tab10"]
    return {m: cmap(i % 10) for i, m in enumerate(sorted(set(methods)))}


def _draw_metric(ax: Axes, df: pd.DataFrame, metric: str, colours: dict, confidence: float, resamples: int, seed: int) -> None:
    curve = learning_curve(df, metric, confidence=confidence, resamples=resamples, seed=seed)
    trained = bool((curve["env_step"] > 0).any())
    drawn: list[np.ndarray] = []
    for method, group in curve.groupby("method", sort=True):
        group = group.sort_values("env_step")
        x = group["env_step"].to_numpy()
        colour = colours[str(method)]
        if trained and (x == 0).all():
            # A method without training (random, oracle) is a reference level, not a curve.
            ax.axhline(float(group["mean"].iloc[0]), color=colour, linestyle="--", linewidth=1.2, label=f"{method} (untrained reference)")
            drawn.append(group["mean"].to_numpy())
            continue
        ax.plot(x, group["mean"].to_numpy(), color=colour, label=str(method), marker="o" if len(x) < 12 else None, ms=3)
        ax.fill_between(x, group["low"].to_numpy(), group["high"].to_numpy(), color=colour, alpha=0.2, linewidth=0)
        drawn += [group["mean"].to_numpy(), group["low"].to_numpy(), group["high"].to_numpy()]
    ax.set_title(METRIC_LABELS[metric])
    ax.set_xlabel("env steps")
    ax.set_ylabel(METRIC_LABELS[metric])
    if metric == "discounted_return":
        ax.set_ylim(*_return_limits(np.concatenate(drawn)))
    elif metric == "accepting_visits":
        ax.set_ylim(0.0, max(1.0, 1.08 * float(np.nanmax(np.concatenate(drawn)))))
    else:
        ax.set_ylim(*_RATE_LIMITS)
    ax.grid(True, alpha=0.3)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))


def _check(df: pd.DataFrame) -> None:
    if df.empty:
        raise ValueError("no evaluation rows to plot")


def plot_learning_curves(
    df: pd.DataFrame,
    *,
    metrics: Sequence[str] | None = None,
    title: str | None = None,
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> Figure:
    """Figure 3 style: one panel per metric (default `default_metrics`), one line per method, mean
    over runs with a bootstrap band."""
    _check(df)
    metrics = default_metrics(df) if metrics is None else metrics
    colours = method_colours(df["method"].astype(str).unique())
    fig = Figure(figsize=(5.2 * len(metrics), 3.8), layout="constrained")
    axes = fig.subplots(1, len(metrics), squeeze=False)[0]
    for ax, metric in zip(axes, metrics, strict=True):
        _draw_metric(ax, df, metric, colours, confidence, resamples, seed)
    axes[0].legend(loc="best", fontsize="small")
    head = f"{title}\n" if title else ""
    fig.suptitle(f"{head}{band_caption(df, confidence)}", fontsize="small")
    return fig


def band_caption(df: pd.DataFrame, confidence: float) -> str:
    """What the line and the shaded band are, per method: over runs (seeds) when a method has several,
    over episodes when it has one (learning_curve's rule)."""
    runs = df.groupby("method")["run"].nunique()
    several = [f"{m} ({n} runs)" for m, n in runs.items() if n > 1]
    single = [str(m) for m, n in runs.items() if n == 1]
    parts = []
    if several:
        parts.append(f"mean over runs, {confidence:.0%} bootstrap band over runs: {', '.join(several)}")
    if single:
        parts.append(f"one run, mean over episodes with a {confidence:.0%} bootstrap band over episodes: {', '.join(single)}")
    return "; ".join(parts)


def plot_minigrid_figure(
    df: pd.DataFrame,
    *,
    rendering: np.ndarray | None = None,
    title: str | None = None,
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> Figure:
    """Figure 4 style: (rendering of the env, if given) and the success rate curve."""
    _check(df)
    colours = method_colours(df["method"].astype(str).unique())
    panels = 2 if rendering is not None else 1
    fig = Figure(figsize=(4.4 * panels + 0.8, 3.8), layout="constrained")
    axes = fig.subplots(1, panels, squeeze=False)[0]
    if rendering is not None:
        axes[0].imshow(rendering)
        axes[0].set_axis_off()
        axes[0].set_title("environment")
    curve_ax = axes[-1]
    _draw_metric(curve_ax, df, "success_rate", colours, confidence, resamples, seed)
    curve_ax.legend(loc="best", fontsize="small")
    fig.suptitle(f"{title}\n{band_caption(df, confidence)}" if title else band_caption(df, confidence), fontsize="small")
    return fig
