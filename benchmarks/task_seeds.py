"""One suite over several seeds, task by task: each task's success rate in each seed's file, and
its mean over the seeds with a Student-t interval.

    python3 benchmarks/task_seeds.py EVAL.csv ... [--metric success] [--successes] [--out table.md]

Reads `ltlx eval` CSVs (one trained run per file, each seed's final evaluation of the same suite)
at each file's largest env step. A target stated per task over seeds ("every formula ≥ 0.9, mean
of three seeds") is read off the `mean` column; the last row pools every task. `--successes`
averages over the successful episodes only: `--metric steps --successes` is DeepLTL's mean steps
to success.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from ltlx.cli.output import emit_report
from ltlx.eval.stats import mean_ci


def per_task(path: Path, metric: str, successes: bool = False) -> tuple[int, pd.Series]:
    """The file's training seed and metric's mean per task (plus "all"), at its largest env step,
    over every episode or (`successes`) the successful ones."""
    frame = pd.read_csv(path)
    if frame.empty or metric not in frame:
        raise ValueError(f"{path}: no episodes with a {metric!r} column")
    frame = frame[frame["env_step"] == frame["env_step"].max()]
    if successes:
        frame = frame[frame["success"] == 1]
    seeds = frame["seed"].unique()
    if len(seeds) != 1:
        raise ValueError(f"{path}: expected one training seed, found {sorted(seeds)}")
    means = frame.groupby("task", sort=True)[metric].mean()
    return int(seeds[0]), pd.concat([means, pd.Series({"all": frame[metric].mean()})])


def table(paths: list[Path], metric: str, successes: bool = False) -> str:
    columns = dict(per_task(p, metric, successes) for p in paths)
    if len(columns) != len(paths):
        raise ValueError("two files have the same training seed")
    frame = pd.DataFrame(columns).sort_index(axis=1)
    head = ["task", *(f"seed {s}" for s in frame.columns), "mean [95 % t]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    rates = bool(((frame >= 0) & (frame <= 1)).all().all())  # a rate's interval stays within [0, 1]
    for task, row in frame.iterrows():
        ci = mean_ci(row.dropna().to_numpy())
        if rates:
            ci = ci.within(0.0, 1.0)
        cells = [f"{v:.2f}" if rates else f"{v:.1f}" for v in row]
        lines.append(f"| {task} | " + " | ".join(cells) + f" | {ci} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("csv", nargs="+", type=Path, help="ltlx eval CSVs, one trained run (seed) each")
    p.add_argument("--metric", default="success", help="per-episode column to average (default: success)")
    p.add_argument("--successes", action="store_true", help="average over successful episodes only")
    p.add_argument("--out", type=Path, default=None, help="also write the table to this Markdown file")
    args = p.parse_args(argv)
    return emit_report(lambda: table(args.csv, args.metric, args.successes), args.out)


if __name__ == "__main__":
    sys.exit(main())
