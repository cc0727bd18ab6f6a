"""Published peer results as data (`published/*.csv` of each registry root: the built-in
`ltlx/registry/published/`, then the user's `experiments/published/`), for tables beside ltlx's runs.

These numbers come from other code, other environment implementations and other training
budgets (each file's header comment and `source` column say where from); tables mark them
"published" and never pool them with ltlx's own episodes.

Columns: source, env, method, task (the formula as published), suite_task (the ltlx suite task
with that formula, or empty), metric (success_rate, mean_steps_success; accepting_visits, the mean
accepting visits per episode of an infinite-horizon task), mean, std (sample std over seeds),
n_seeds, episodes_per_seed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ltlx.config.registry import registry_roots

__all__ = ["PUBLISHED_COLUMNS", "load_published", "published_files", "published_for_suite", "published_per_task"]

PUBLISHED_COLUMNS = (
    "source",
    "env",
    "method",
    "task",
    "suite_task",
    "metric",
    "mean",
    "std",
    "n_seeds",
    "episodes_per_seed",
)


def published_files() -> list[Path]:
    """The `published/*.csv` files of every registry root; a user file replaces a built-in one of the same name."""
    by_name = {p.name: p for root in registry_roots() for p in sorted((root / "published").glob("*.csv"))}
    return [by_name[n] for n in sorted(by_name)]


def load_published(paths: list[Path] | None = None) -> Any:
    """Every published-results CSV (default: `published_files()`) as one DataFrame."""
    import pandas as pd

    files = published_files() if paths is None else list(paths)
    frames = []
    for path in files:
        df = pd.read_csv(path, comment="#", dtype={"suite_task": "string", "task": "string"}, keep_default_na=False)
        missing = [c for c in PUBLISHED_COLUMNS if c not in df.columns]
        if missing:
            raise ValueError(f"{path}: published-results CSV lacks column {missing[0]!r}")
        frames.append(df[list(PUBLISHED_COLUMNS)])
    if not frames:
        return pd.DataFrame({c: pd.Series(dtype="object") for c in PUBLISHED_COLUMNS})
    return pd.concat(frames, ignore_index=True)


def published_for_suite(published: Any, task_names: list[str] | tuple[str, ...]) -> Any:
    """Per published method, the suite-level numbers over the suite tasks it reports.

    Returns columns method, tasks (how many suite tasks it reports), success_rate (mean over those
    tasks of the per-task means; every task had the same number of episodes), mean_steps_success,
    accepting_visits (likewise; NaN without infinite-horizon rows), source. Empty if no published
    row names one of `task_names`.
    """
    import pandas as pd

    rows = published[published["suite_task"].isin(list(task_names))]
    out = []
    for method, group in rows.groupby("method", sort=True):
        sr = group[group["metric"] == "success_rate"]
        steps = group[group["metric"] == "mean_steps_success"]
        visits = group[group["metric"] == "accepting_visits"]
        out.append(
            {
                "method": method,
                "tasks": int((sr if len(sr) else visits)["suite_task"].nunique()),
                "success_rate": float(sr["mean"].mean()) if len(sr) else float("nan"),
                "mean_steps_success": float(steps["mean"].mean()) if len(steps) else float("nan"),
                "accepting_visits": float(visits["mean"].mean()) if len(visits) else float("nan"),
                "source": "; ".join(sorted(set(group["source"]))),
            }
        )
    return pd.DataFrame(out, columns=["method", "tasks", "success_rate", "mean_steps_success", "accepting_visits", "source"])


def published_per_task(published: Any, task_names: list[str] | tuple[str, ...], metric: str) -> Any:
    """The published `metric` of every suite task that has one: columns suite_task, task (as
    published), method, mean, std, n_seeds, source; in suite order, then by method. For
    accepting visits a per-task view is the meaningful one: a stay task's hundreds of visits and a
    patrol's few do not average into anything."""
    rows = published[published["suite_task"].isin(list(task_names)) & (published["metric"] == metric)]
    order = {name: k for k, name in enumerate(task_names)}
    rows = rows.assign(_order=rows["suite_task"].map(order)).sort_values(["_order", "method"], kind="stable")
    return rows[["suite_task", "task", "method", "mean", "std", "n_seeds", "source"]].reset_index(drop=True)
