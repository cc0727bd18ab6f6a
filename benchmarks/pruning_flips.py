"""Which proof threshold keeps an explorer's often-reached goals plannable: a run's own goal log,
re-judged.

    python3 benchmarks/pruning_flips.py RUN [RUN ...] --after 100000 --out flips.csv

Reads each run's `goals.csv` (one row per tracked goal every `explorer.log_every` steps, with its
plausibility verdict, recent pursuit success and GVF gap) and lists every logged point, after
`--after` env steps, at which a single-literal reach goal was judged implausible. For each such
point it says whether `explorer.mastered_controllable` with a proof threshold `tau_proven` of each
of `--thresholds` would have kept the goal controllable (recent success above the threshold over
at least `--min-attempts` pursuits). An implausible single-literal reach goal prunes every edge
that needs it, so on ZoneEnv one such point is enough for every `chain` plan to vanish.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from ltlx.files import write_csv_atomic


def flips(run: Path, after: int, thresholds: list[float], min_attempts: int) -> list[dict[str, object]]:
    goals = pd.read_csv(run / "goals.csv")
    single = goals["goal"].str.fullmatch(r"reach\([^!&\s()]+\)")
    pruned = goals[single & (goals["plausible"] == 0) & (goals["step"] > after)]
    rows = []
    for _, g in pruned.iterrows():
        row: dict[str, object] = {"run": run.name, "step": int(g["step"]), "goal": g["goal"], "success_rate": g["success_rate"],
                                  "recent_attempts": int(g["recent_attempts"]), "gap": g["gap"]}  # fmt: skip
        for tau in thresholds:
            row[f"kept_at_{tau:g}"] = int(g["recent_attempts"] >= min_attempts and g["success_rate"] > tau)
        rows.append(row)
    return rows


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--after", type=int, default=100_000, help="ignore points up to this env step (goals not yet learned)")
    parser.add_argument("--thresholds", type=float, nargs="+", default=[0.7, 0.5])
    parser.add_argument("--min-attempts", type=int, default=5)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    rows = [r for run in args.runs for r in flips(run, args.after, args.thresholds, args.min_attempts)]
    for run in args.runs:
        mine = [r for r in rows if r["run"] == run.name]
        points = len({r["step"] for r in mine})
        kept = ", ".join(f"tau_proven {t:g}: {len({r['step'] for r in mine if not r[f'kept_at_{t:g}']})}" for t in args.thresholds)
        print(f"{run.name}: {points} logged points with a single-literal reach goal pruned after {args.after:,} steps; still pruned with {kept}")
    columns = ["run", "step", "goal", "success_rate", "recent_attempts", "gap"] + [f"kept_at_{t:g}" for t in args.thresholds]
    write_csv_atomic(args.out, columns, rows)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
