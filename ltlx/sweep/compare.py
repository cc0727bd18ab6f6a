"""The sweep's comparison, over the trials that finished: what `ltlx eval --compare` and `ltlx plot`
make of their learning curves, with the reference levels and the final evaluations beside them.

Per eval suite (in the sweep folder, or SWEEP/SUITE/ when the sweep has several suites):

- curves/TRIAL.csv: a copy of each finished trial's learning curve (RUN/eval/SUITE.csv);
- compare.csv: `compare_table` of the curves and the reference levels at the largest budget every
  arm reached, with the env steps at which an arm's mean success rate first reaches the threshold;
- SUITE.png: the learning curves (mean over seeds, bootstrap band), references dashed;
- compare_final.csv: with final evaluations, `compare_table` of those at the last evaluated step;
- table.md: the final evaluation's rates and return (or, without one, the curves' at the budget)
  beside the curves' steps to the threshold;
- significance.csv (and lines under table.md): each arm's final success over its seeds against
  the first experiment's arm, by Welch's t-test (difference, t, df, p, Hedges' g); written when
  some arm and the first one have two seeds or more.

And for the whole sweep: timing.csv (per trial: env steps, the sweep's wall time, the training
loop's own clock and rate) and goals/TRIAL.csv (the explorer methods' last goal-statistics snapshot).

Rows are compared per arm: the seeds of one experiment at one grid point. An arm is labelled by
its method when every arm of the suite has its own method and the grid varies nothing (the
baseline comparison: ltlx, gcrl-ltl, ...), else by its experiment and grid point
(`zones agent.batch_size=128`); run names are the trial ids, unique within the sweep.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ltlx.config.schema import TaskSuite
from ltlx.files import atomic_path, write_text_atomic
from ltlx.sweep.plan import SweepPlan, TrialPlan

if TYPE_CHECKING:
    import pandas as pd

REFERENCE_METHODS = ("random", "oracle")


@dataclass(frozen=True, slots=True)
class FinishedTrial:
    trial: TrialPlan
    run: Path
    wall_s: float
    final_csv: Path | None
    """Its final evaluation, if that finished."""


@dataclass(frozen=True, slots=True)
class SuiteComparison:
    suite: str
    folder: Path
    curves: pd.DataFrame
    """compare_table of the learning curves (and references)."""
    final: pd.DataFrame | None
    """compare_table of the final evaluations, if any finished."""
    figure: Path | None
    table: Path


def arm_labels(trials: Sequence[TrialPlan]) -> dict[str, str]:
    """trial id -> its arm's label in the comparison (see the module docstring)."""
    arms = {t.spec.arm: t.method for t in trials}
    by_method = len(set(arms.values())) == len(arms) and not any(t.spec.point for t in trials)
    return {t.id: t.method if by_method else t.spec.arm for t in trials}


def _copy(source: Path, target: Path) -> None:
    with atomic_path(target) as tmp:
        shutil.copyfile(source, tmp)


def _rows(files: Sequence[tuple[Path, str, str]]) -> pd.DataFrame:
    """Episode rows of (csv, method label, run label) files, relabelled."""
    import pandas as pd

    from ltlx.eval.results_csv import read_eval_csv

    frames = []
    for path, method, run in files:
        df = read_eval_csv(path)
        df["method"], df["run"] = method, run
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def markdown_table(headline: pd.DataFrame, curves: pd.DataFrame, threshold: float) -> str:
    """The side-by-side table: each arm's rates and return with intervals (from `headline`: the
    final evaluation, or the curves) and the curves' env steps to a mean success rate of `threshold`."""

    def cell(row: pd.Series, metric: str) -> str:
        return f"{row[metric]:.2f} [{row[metric + '_low']:.2f}, {row[metric + '_high']:.2f}]"

    reached_at = curves.set_index("method")["steps_to_threshold"]
    lines = [
        f"| method | runs | env steps | episodes | success rate | violation rate | discounted return | steps to success ≥ {threshold:g} |",
        "|---|---:|---:|---:|---|---|---|---:|",
    ]
    for _, row in headline.iterrows():
        reached = reached_at.get(row["method"], math.nan)
        steps = "—" if row["method"] in REFERENCE_METHODS else ("not reached" if math.isnan(reached) else f"{int(reached):,}")
        lines.append(
            f"| {row['method']} | {row['runs']} | {row['evaluated_at']} | {row['episodes']} | {cell(row, 'success_rate')} | "
            f"{cell(row, 'violation_rate')} | {cell(row, 'discounted_return')} | {steps} |"
        )
    return "\n".join(lines) + "\n"


def _seeds(n: int) -> str:
    return f"{n} seed" if n == 1 else f"{n} seeds"


def significance_markdown(significance: pd.DataFrame) -> str:
    """Welch's test of each arm's final success over seeds against the reference arm's, as lines
    under the table (arms with one seed get "one seed: no test")."""
    if significance.empty:
        return ""
    reference = significance["reference"].iloc[0]
    lines = ["", f"Final success over seeds against {reference} (Welch's t-test, two-sided):", ""]
    for _, row in significance.iterrows():
        if math.isnan(row["p_value"]):
            verdict = "one seed on a side: no test"
        else:
            verdict = f"t = {row['t']:.2f}, df = {row['df']:.1f}, p = {row['p_value']:.3g}, Hedges' g = {row['hedges_g']:.2f}"
        lines.append(
            f"- {row['method']} ({_seeds(row['runs'])}) {row['success_rate']:.2f} vs {row['reference_success_rate']:.2f} "
            f"({_seeds(row['reference_runs'])}): difference {row['difference']:+.2f}; {verdict}"
        )
    return "\n".join(lines) + "\n"


def _timing(plan: SweepPlan, finished: Sequence[FinishedTrial]) -> None:
    import pandas as pd

    records = []
    for f in finished:
        steps, seconds = train_seconds(f.run)
        records.append({
            "trial": f.trial.id, "experiment": f.trial.spec.experiment, "method": f.trial.method, "seed": f.trial.spec.seed,
            "run": f.run.name, "env_steps": steps, "wall_s": round(f.wall_s, 1), "train_s": round(seconds, 1),
            "train_steps_per_s": round(steps / seconds, 1) if seconds > 0 else math.nan,
        })  # fmt: skip
    if records:
        table = pd.DataFrame(records).sort_values(["seed", "experiment", "trial"])
        write_text_atomic(plan.layout.timing, table.to_csv(index=False))


def train_seconds(run: Path) -> tuple[int, float]:
    """(env steps, seconds of training) from a run's metrics.csv: the loops log their own clock."""
    import pandas as pd

    metrics = pd.read_csv(run / "metrics.csv")
    last = metrics.iloc[-1]
    for column in ("time/elapsed_s", "time/train_s"):
        if column in metrics.columns:
            return int(last["step"]), float(last[column])
    return int(last["step"]), math.nan


def _goal_snapshots(plan: SweepPlan, finished: Sequence[FinishedTrial]) -> None:
    import pandas as pd

    for f in finished:
        goals = f.run / "goals.csv"
        if goals.exists():
            df = pd.read_csv(goals)
            write_text_atomic(plan.layout.goals_csv(f.trial.id), df[df["step"] == df["step"].max()].to_csv(index=False))


def compare_sweep(
    plan: SweepPlan,
    finished: Sequence[FinishedTrial],
    references: Sequence[Path],
    suites: dict[str, TaskSuite],
    *,
    threshold: float = 0.8,
    confidence: float = 0.95,
    seed: int = 0,
) -> list[SuiteComparison]:
    """Write the comparison files (module docstring) from the finished trials and the reference
    CSVs that exist; one SuiteComparison per suite with at least one finished trial."""
    from ltlx.eval.aggregate import compare_table, significance_table
    from ltlx.plots.figures import save_figure, suite_figure

    _timing(plan, finished)
    _goal_snapshots(plan, finished)
    labels = arm_labels(plan.trials)
    results = []
    for suite in plan.suites:
        mine = [f for f in finished if f.trial.suite == suite and (f.run / "eval" / f"{suite}.csv").exists()]
        if not mine:
            continue
        folder = plan.suite_dir(suite)
        curve_files = []
        for f in mine:
            copy = folder / "curves" / f"{f.trial.id}.csv"
            _copy(f.run / "eval" / f"{suite}.csv", copy)
            curve_files.append((copy, labels[f.trial.id], f.trial.id))
        levels = [(p, p.stem, p.stem) for p in references if p.parent == folder and p.exists()]
        rows = _rows(curve_files + levels)
        curves = compare_table(rows, None, threshold=threshold, confidence=confidence)
        write_text_atomic(folder / "compare.csv", curves.to_csv(index=False))
        figure = folder / f"{suite}.png"
        save_figure(suite_figure(rows, suites.get(suite), title=f"suite {suite}", seed=seed), figure)
        final = None
        finals = [(f.final_csv, labels[f.trial.id], f.trial.id) for f in mine if f.final_csv is not None]
        if finals:
            final_rows = _rows(finals + levels)
            # Each run's final policy, whatever its last step: LTL2Action's PPO ends on an update
            # boundary past the budget, the others on it.
            final = compare_table(final_rows, [int(final_rows["env_step"].max())], threshold=threshold, confidence=confidence)
            write_text_atomic(folder / "compare_final.csv", final.to_csv(index=False))
        # The first arm of the grid (the first experiment named: ltlx in the paper's study) is the
        # one the others are tested against.
        tested = final_rows if finals else rows
        tested = tested[~tested["method"].isin(REFERENCE_METHODS)]
        reference = labels[plan.trials[0].id]
        significance = None
        if reference in set(tested["method"]) and tested["method"].nunique() > 1:
            significance = significance_table(tested, reference, int(tested["env_step"].max()) if finals else None)
            if significance["p_value"].isna().all():  # one seed per arm: nothing to test
                significance = None
            else:
                write_text_atomic(folder / "significance.csv", significance.to_csv(index=False))
        table = folder / "table.md"
        text = markdown_table(final if final is not None else curves, curves, threshold)
        write_text_atomic(table, text + (significance_markdown(significance) if significance is not None else ""))
        results.append(SuiteComparison(suite, folder, curves, final, figure, table))
    return results

