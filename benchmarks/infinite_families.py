"""Accepting visits per task family of the infinite-horizon suites, against a reference level.

    python3 benchmarks/infinite_families.py EVAL.csv [EVAL.csv ...] --reference ORACLE.csv [--out table.md]

Reads `ltlx eval` CSVs of the `infinite` suite (or `deepltl-infinite`), groups the episodes by
method and task family (the task id after its number: `inf-008-patrol2` is a `patrol2`; the
DeepLTL tasks are one family each), and prints one Markdown row per family: mean accepting visits
per episode of every method (over all its files: one file per seed gives the seeds' pooled mean and
the per-seed means beside it), its ratio to the reference's mean on the same family, and the share
of episodes that hit a rejecting sink. The families are the unit of the infinite-horizon targets
(patrols: visits ≥ 80 % of the oracle's; `G !p` parts: no rejecting sink in ≥ 95 % of episodes).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import pandas as pd

from ltlx.cli.output import emit_report

FAMILY = re.compile(r"^[a-z]+-\d+-(?P<family>.+)$")


def family(task: str) -> str:
    """`inf-008-patrol2` -> `patrol2`; a task id without a family suffix is its own family."""
    match = FAMILY.match(task)
    return match["family"] if match else task


def read(paths: list[Path]) -> pd.DataFrame:
    frames = []
    for path in paths:
        data = pd.read_csv(path)
        missing = {"method", "seed", "task", "accepting_visits", "rejecting_sink"} - set(data.columns)
        if missing:
            raise ValueError(f"{path}: not an infinite-horizon eval CSV (no {', '.join(sorted(missing))} column)")
        frames.append(data.assign(file=str(path)))
    data = pd.concat(frames, ignore_index=True)
    return data.assign(family=data["task"].map(family))


def table(data: pd.DataFrame, reference: pd.DataFrame) -> str:
    ref = reference.groupby("family")["accepting_visits"].mean()
    methods = sorted(data["method"].unique())
    header = ["family", "reference visits"]
    for m in methods:
        header += [f"{m} visits (per seed)", f"{m} / reference", f"{m} rejecting sinks"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for fam in sorted(data["family"].unique()):
        row = [fam, f"{ref.get(fam, float('nan')):.2f}"]
        for m in methods:
            part = data[(data["method"] == m) & (data["family"] == fam)]
            if part.empty:
                row += ["–", "–", "–"]
                continue
            per_seed = part.groupby("seed")["accepting_visits"].mean()
            mean = part["accepting_visits"].mean()
            seeds = " / ".join(f"{v:.2f}" for v in per_seed) if len(per_seed) > 1 else ""
            row += [f"{mean:.2f}" + (f" ({seeds})" if seeds else ""), f"{mean / ref[fam]:.2f}" if fam in ref and ref[fam] > 0 else "–",
                    f"{int(part['rejecting_sink'].sum())} of {len(part)}"]  # fmt: skip
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csv", nargs="+", type=Path, help="ltlx eval CSVs of an infinite-horizon suite")
    parser.add_argument("--reference", type=Path, required=True, help="the reference level's CSV (e.g. the oracle's)")
    parser.add_argument("--out", type=Path, help="also write the table to this Markdown file")
    args = parser.parse_args(argv)
    return emit_report(lambda: table(read(args.csv), read([args.reference])), args.out)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
