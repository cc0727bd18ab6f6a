"""An ablation over seeds: one setting against another, seed by seed, with a paired t-test.

    python3 benchmarks/paired_seeds.py --base LABEL EVAL.csv ... --treated LABEL EVAL.csv ... [--metric success] [--task TASK] [--out table.md]

Reads `ltlx eval` CSVs (one trained run per file, e.g. each seed's final evaluation of a suite),
takes each file's mean of `--metric` over its episodes at its largest env step, and pairs the two
settings' files by training seed. Prints one Markdown row per seed (base, treated, difference),
then each setting's mean over the paired seeds with a Student-t interval, and the paired t-test of
the difference (its interval and two-sided p-value). Pairing is what makes a handful of seeds
informative: a seed's layouts and random streams are shared by both settings, so the per-seed
differences vary less than the two settings' values do. `--task` keeps one task's episodes (e.g.
one family of an infinite suite, with `--metric accepting_visits`).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import pandas as pd

from ltlx.cli.output import emit_report
from ltlx.eval.stats import mean_ci, paired_test


def per_seed(paths: list[Path], metric: str, task: str | None = None) -> pd.Series:
    """metric's mean per training seed (index), one file per seed, at each file's largest env step;
    with `task`, over that task's episodes only."""
    values: dict[int, float] = {}
    for path in paths:
        data = pd.read_csv(path)
        missing = {"seed", "env_step", metric} - set(data.columns)
        if missing:
            raise ValueError(f"{path}: not an ltlx eval CSV with {metric!r} (no {', '.join(sorted(missing))} column)")
        if task is not None:
            data = data[data["task"] == task] if "task" in data.columns else data.iloc[:0]
        if data.empty:
            raise ValueError(f"{path}: no episodes" + ("" if task is None else f" of task {task!r}"))
        last = data[data["env_step"] == data["env_step"].max()]
        seeds = last["seed"].unique()
        if len(seeds) != 1:
            raise ValueError(f"{path}: holds seeds {sorted(int(s) for s in seeds)}; give one file per trained run")
        seed = int(seeds[0])
        if seed in values:
            raise ValueError(f"{path}: seed {seed} is given twice")
        values[seed] = float(last[metric].astype(float).mean())
    return pd.Series(values, dtype=float).sort_index()


def table(base: tuple[str, pd.Series], treated: tuple[str, pd.Series], metric: str, task: str | None = None) -> str:
    (base_label, a), (treated_label, b) = base, treated
    seeds = sorted(set(a.index) & set(b.index))
    if len(seeds) < 2:
        raise ValueError(f"need at least two seeds in both settings, got {len(seeds)} in common")
    base_values, treated_values = a.loc[seeds].to_numpy(), b.loc[seeds].to_numpy()
    lines = [f"| seed | {base_label} | {treated_label} | difference |", "|---|---:|---:|---:|"]
    for seed, va, vb in zip(seeds, base_values, treated_values, strict=True):
        lines.append(f"| {seed} | {va:.3f} | {vb:.3f} | {vb - va:+.3f} |")
    ca, cb, test = mean_ci(base_values), mean_ci(treated_values), paired_test(treated_values, base_values)
    lines.append(
        f"| mean [95 % t] | {ca} | {cb} "
        f"| {test.difference:+.3f} [{test.low:+.3f}, {test.high:+.3f}] |"
    )
    unpaired = sorted(set(a.index) ^ set(b.index))
    note = f"; seeds without a pair, left out: {', '.join(map(str, unpaired))}" if unpaired else ""
    if math.isfinite(test.t) and (test.t != 0.0 or test.high > test.low):
        verdict = f"paired t = {test.t:.2f}, df = {test.df:.0f}, two-sided p = {test.p_value:.3f}"
    else:
        # Equal differences leave the t-test no spread to judge them by: say so rather than print
        # its limit, p = 0 (or 1), which reads as certainty.
        verdict = f"every seed's difference is {test.difference:+.3f}, so the paired t-test has no spread to judge by (no p-value)"
    what = metric if task is None else f"{metric} on {task}"
    return "\n".join(lines) + f"\n\n{what}, {treated_label} − {base_label} over {len(seeds)} seeds: {verdict}{note}\n"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", nargs="+", required=True, metavar="LABEL CSV", help="the base setting's label, then its eval CSVs")
    parser.add_argument("--treated", nargs="+", required=True, metavar="LABEL CSV", help="the treated setting's label, then its eval CSVs")
    parser.add_argument("--metric", default="success", help="the CSV column to compare (default: success)")
    parser.add_argument("--task", help="compare this task's episodes only (the CSVs' task column)")
    parser.add_argument("--out", type=Path, help="also write the table to this Markdown file")
    args = parser.parse_args(argv)

    def build() -> str:
        groups = []
        for name, given in (("--base", args.base), ("--treated", args.treated)):
            if len(given) < 2:
                raise ValueError(f"{name}: give a label, then the CSVs")
            groups.append((given[0], per_seed([Path(p) for p in given[1:]], args.metric, args.task)))
        return table(groups[0], groups[1], args.metric, args.task)

    return emit_report(build, args.out)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
