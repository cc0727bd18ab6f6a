"""When a run's recombined goals entered tracking, and what became of them.

    python3 benchmarks/recombined_goals.py RUN [RUN ...] [--at STEP] [--out DIR]

Reads each explorer run's `goals.csv` (one row per tracked goal at every logged step) and lists
every goal that recombination added (§3.2: conjunctions of mastered goals, up to
`recombination.max_tracked` goals in all): the step it first appears at, and at step STEP (default:
the last logged step) its count N(g), pursuits and recent success. The summary line says how many
entered at each step and how many are common by STEP (N ≥ 1,000, novelty ≤ 0.001): slots that
recombination filled early with conjunctions the agent already brings about all the time are not
free for the conjunctions of goals mastered later.

Writes OUT/recombined_goals_RUN.csv (run, goal, added_at, step, count, pursuits, success_rate) when
--out is given, and prints the table.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ltlx.files import read_csv_rows, write_csv_atomic

COLUMNS = ("run", "goal", "added_at", "step", "count", "pursuits", "success_rate")
COMMON = 1_000
"""N(g) from which a goal counts as common (novelty 1/N ≤ 0.001)."""


@dataclass(frozen=True, slots=True)
class RecombinedGoal:
    goal: str
    added_at: int
    step: int
    count: int
    pursuits: int
    success_rate: float


def recombined_goals(rows: Sequence[dict[str, str]], at: int | None = None) -> list[RecombinedGoal]:
    """The recombined goals tracked at step `at` (None: the last logged step), in the order they entered."""
    steps = sorted({int(r["step"]) for r in rows})
    if not steps:
        return []
    at = steps[-1] if at is None else max((s for s in steps if s <= at), default=steps[0])
    added: dict[str, int] = {}
    now: dict[str, dict[str, str]] = {}
    for r in rows:
        if r["recombined"] != "1" or int(r["step"]) > at:
            continue
        added.setdefault(r["goal"], int(r["step"]))
        if int(r["step"]) == at:
            now[r["goal"]] = r
    out = [
        RecombinedGoal(
            goal=g, added_at=added[g], step=at, count=int(r["count"]), pursuits=int(r["pursuits"]),
            success_rate=float(r["success_rate"]) if r["success_rate"] not in ("", "nan") else float("nan"),
        )
        for g, r in now.items()
    ]  # fmt: skip
    return sorted(out, key=lambda x: (x.added_at, x.goal))


def summary(goals: Sequence[RecombinedGoal]) -> str:
    if not goals:
        return "no recombined goals"
    entered = ", ".join(f"{n} at {s:,}" for s, n in sorted(Counter(g.added_at for g in goals).items()))
    common = sum(g.count >= COMMON for g in goals)
    return f"{len(goals)} recombined goals at step {goals[0].step:,}; entered: {entered}; common (N >= {COMMON:,}): {common}"


def read(run: Path) -> list[dict[str, str]]:
    path = run / "goals.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{run}: no goals.csv (is it an explorer run folder?)")
    return read_csv_rows(path)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="explorer run folders")
    parser.add_argument("--at", type=int, default=None, help="the step to report (default: the last logged one)")
    parser.add_argument("--out", type=Path, help="folder for recombined_goals_RUN.csv")
    args = parser.parse_args(argv)
    for run in args.runs:
        try:
            goals = recombined_goals(read(run), args.at)
        except FileNotFoundError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        print(f"{run.name}: {summary(goals)}")
        for g in goals:
            print(f"  {g.goal:60s} added at {g.added_at:>8,}  N {g.count:>7,}  pursuits {g.pursuits:>6,}  success {g.success_rate:.2f}")
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            path = args.out / f"recombined_goals_{run.name}.csv"
            values = ([run.name, g.goal, g.added_at, g.step, g.count, g.pursuits, g.success_rate] for g in goals)
            write_csv_atomic(path, COLUMNS, (dict(zip(COLUMNS, v, strict=True)) for v in values))
            print(f"  -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
