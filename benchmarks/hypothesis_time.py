"""Where a run's pursued hypotheses spent its env steps, by template family and outcome.

    python3 benchmarks/hypothesis_time.py --runs RUN [RUN ...] [--mention holding_green_key facing_green_door] [--after STEP] [--out DIR]

Reads each run's `hypotheses.csv` (one row per sampled hypothesis; the explorer writes it) and
counts, over the pursued ones, per template family (`hold-3+preconditions` counts as `hold`) and
outcome (accepted, time_limit, no_plan, violated): hypotheses, env steps, their share of all pursued
steps, and mean replans. A family whose hypotheses run into the episode's time limit after many
replans is one whose task graph lets the agent start over (F(a & (a U b)) after losing a).

`--mention P …` adds, per run, the pursued hypotheses whose formula names every P as a positive
literal (`!P` does not count) and how many of them were satisfied: how often the high level posed
a task about a given conjunction at all. `--after STEP` keeps the hypotheses resolved after env
step STEP (`step_resolved`): the part of a run continued from a checkpoint.

Writes OUT/hypothesis_time_RUN.csv (run, family, outcome, hypotheses, steps, share, mean_replans)
when --out is given, and prints the table.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ltlx.files import read_csv_rows, write_csv_atomic

COLUMNS = ("run", "family", "outcome", "hypotheses", "steps", "share", "mean_replans")


@dataclass(frozen=True, slots=True)
class FamilyTime:
    family: str
    outcome: str
    hypotheses: int
    steps: int
    share: float
    mean_replans: float


def family(template: str) -> str:
    """`hold-3+preconditions` -> `hold`; `sequence-1` -> `sequence`."""
    return template.split("+", 1)[0].rsplit("-", 1)[0]


def pursued(rows: Iterable[dict[str, str]]) -> list[dict[str, str]]:
    return [r for r in rows if r["pursued"] == "1"]


def resolved_after(rows: Iterable[dict[str, str]], step: int) -> list[dict[str, str]]:
    """The rows whose hypothesis was resolved (pursued to its end, or dropped) after env step `step`."""
    return [r for r in rows if int(r["step_resolved"]) > step]


def family_time(rows: Sequence[dict[str, str]]) -> list[FamilyTime]:
    """Pursued hypotheses grouped by (family, outcome), largest share of the steps first."""
    groups: dict[tuple[str, str], list[dict[str, str]]] = defaultdict(list)
    for r in pursued(rows):
        groups[(family(r["template"]), r["outcome"])].append(r)
    total = sum(int(r["steps"]) for g in groups.values() for r in g) or 1
    out = [
        FamilyTime(
            family=fam, outcome=outcome, hypotheses=len(g), steps=sum(int(r["steps"]) for r in g),
            share=sum(int(r["steps"]) for r in g) / total, mean_replans=sum(int(r["replans"]) for r in g) / len(g),
        )
        for (fam, outcome), g in groups.items()
    ]  # fmt: skip
    return sorted(out, key=lambda t: (-t.steps, t.family, t.outcome))


def mentions(formula: str, propositions: Iterable[str]) -> bool:
    """Every proposition appears in `formula` at least once not negated."""
    return all(re.search(rf"(?<![!\w]){re.escape(p)}(?!\w)", formula) for p in propositions)


def read(run: Path) -> list[dict[str, str]]:
    path = run / "hypotheses.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{run}: no hypotheses.csv (is it an explorer run folder?)")
    return read_csv_rows(path)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", nargs="+", type=Path, required=True, help="explorer run folders")
    parser.add_argument("--mention", nargs="*", default=[], help="count pursued hypotheses naming all these propositions")
    parser.add_argument("--after", type=int, default=None, help="only hypotheses resolved after this env step")
    parser.add_argument("--out", type=Path, help="folder for hypothesis_time_RUN.csv")
    args = parser.parse_args(argv)
    for run in args.runs:
        try:
            rows = read(run)
        except FileNotFoundError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        if args.after is not None:
            rows = resolved_after(rows, args.after)
        table = family_time(rows)
        print(f"{run.name}: {len(pursued(rows))} pursued hypotheses")
        for t in table:
            print(f"  {t.family:16s} {t.outcome:11s} {t.hypotheses:5d} hypotheses {t.steps:7d} steps ({t.share:6.1%}), {t.mean_replans:.1f} replans each")
        if args.mention:
            named = [r for r in pursued(rows) if mentions(r["formula"], args.mention)]
            satisfied = sum(r["satisfied"] == "1" for r in named)
            print(f"  naming {' & '.join(args.mention)}: {len(named)} pursued, {satisfied} satisfied")
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            path = args.out / f"hypothesis_time_{run.name}.csv"
            values = ([run.name, t.family, t.outcome, t.hypotheses, t.steps, f"{t.share:.4f}", f"{t.mean_replans:.2f}"] for t in table)
            write_csv_atomic(path, COLUMNS, (dict(zip(COLUMNS, v, strict=True)) for v in values))
            print(f"  -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
