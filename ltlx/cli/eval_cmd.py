"""`ltlx eval`: evaluate runs (or a reference method) on a task suite; compare methods side by side."""

from __future__ import annotations

import math
import sys
from dataclasses import asdict
from pathlib import Path

import pandas as pd
import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from ltlx.cli.errors import CliError
from ltlx.cli.eval_files import load_suite_rows
from ltlx.config.registry import Registry, load_registry
from ltlx.config.run_dir import newest_run
from ltlx.config.schema import TaskSuite
from ltlx.config.strict import ConfigError
from ltlx.eval.aggregate import compare_table, summary_table
from ltlx.eval.evaluate import SuiteCompileError, evaluate_suite
from ltlx.eval.loaders import PolicyLoadError, load_run_policy, scripted_methods, scripted_policy
from ltlx.eval.protocol import TaskPolicy
from ltlx.eval.reference import load_published, published_for_suite
from ltlx.eval.results_csv import COLUMNS, EpisodeRow, EvalCsvError, EvalCsvWriter, read_eval_csv, write_parquet
from ltlx.files import write_text_atomic
from ltlx.taskgraph.goals import GoalSpace


def _suite(registry: Registry, name: str | None) -> TaskSuite:
    if name is None:
        raise CliError(f"--tasks SUITE is required (suites: {', '.join(sorted(registry.suites))})")
    try:
        return registry.suite(name)
    except ConfigError as err:
        raise CliError(str(err)) from None


def _newest_run_for(registry: Registry, suite: TaskSuite, results: Path) -> Path:
    experiments = sorted(e.name for e in registry.experiments.values() if e.eval_suite == suite.name)
    if not experiments:
        raise CliError(f"no experiment evaluates on suite {suite.name!r}; pass --run RUN_DIR or --method {'|'.join(scripted_methods())}")
    found = [r for r in (newest_run(results, e) for e in experiments) if r is not None]
    if not found:
        raise CliError(
            f"no run of experiment {' or '.join(repr(e) for e in experiments)} under {results}/runs; "
            f"train one (ltlx train {experiments[0]}) or pass --run RUN_DIR"
        )
    return max(found, key=lambda p: (p.name.split("__")[-1], p.name))


def _ci(estimate: float, low: float, high: float) -> str:
    if math.isnan(estimate):
        return "—"
    return f"{estimate:.3f} [{low:.3f}, {high:.3f}]"


def _print_summary(console: Console, rows: pd.DataFrame, suite: TaskSuite, header: str, confidence: float) -> None:
    table = Table(title=f"{header} — suite {suite.name} (γ = {suite.gamma:g}), {confidence:.0%} intervals", title_justify="left")
    for col in ("task", "episodes", "success rate", "violation rate", "discounted return", "steps (successes)"):
        table.add_column(col, justify="left" if col == "task" else "right")
    summary = summary_table(rows, confidence=confidence)
    for i, r in enumerate(summary.itertuples(index=False)):
        if i == len(summary) - 1:
            table.add_section()
        table.add_row(
            f"[bold]{r.task}[/bold]" if r.task == "overall" else r.task,
            str(r.episodes),
            _ci(r.success_rate, r.success_low, r.success_high),
            _ci(r.violation_rate, r.violation_low, r.violation_high),
            _ci(r.discounted_return, r.return_low, r.return_high),
            "—" if math.isnan(r.mean_steps_success) else f"{r.mean_steps_success:.1f}",
        )
    console.print(table)
    console.print("rates: Wilson score intervals over episodes; discounted return R·γ^(T−1) (R = +1/−1/0): Student-t interval")


def _print_published(console: Console, suite: TaskSuite) -> None:
    try:
        published = published_for_suite(load_published(), [t.name for t in suite.tasks])
    except (OSError, ValueError):
        return
    if published.empty:
        return
    table = Table(
        title=f"published (different code, env implementation and budget; not ltlx runs) — {suite.name}",
        title_justify="left",
    )
    for col in ("method", "tasks", "success rate", "steps (successes)", "source"):
        table.add_column(col)
    for r in published.itertuples(index=False):
        table.add_row(f"{r.method} (published)", str(r.tasks), f"{r.success_rate:.3f}", f"{r.mean_steps_success:.1f}", r.source)
    console.print(table)


def _evaluate_one(
    policy: TaskPolicy,
    suite: TaskSuite,
    out: Path,
    *,
    episodes: int,
    seed: int,
    num_envs: int,
    max_steps: int | None,
    goal_space: GoalSpace,
    env_kwargs: dict,
    console: Console,
) -> pd.DataFrame:
    total = episodes * len(suite.tasks)
    skipped = 0
    try:
        writer = EvalCsvWriter(out)
    except EvalCsvError as err:
        raise CliError(str(err)) from None
    with writer, Progress(
        TextColumn(f"{policy.method} {policy.run} @ {policy.env_step:,} steps"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as progress:
        bar = progress.add_task("episodes", total=total)

        def on_row(row: EpisodeRow) -> None:
            nonlocal skipped
            skipped += not writer.append(row)
            progress.advance(bar)

        try:
            rows = evaluate_suite(
                policy,
                suite,
                episodes=total,
                seed=seed,
                num_envs=num_envs,
                max_steps=max_steps,
                goal_space=goal_space,
                env_kwargs=env_kwargs,
                on_row=on_row,
            )
        except SuiteCompileError as err:
            raise CliError(str(err)) from None
    if skipped:
        console.print(f"[yellow]{skipped} of {total} rows were already in {out} (same run, suite, env_step, episode) and were kept[/yellow]")
    parquet = write_parquet(read_eval_csv(out), out.with_suffix(".parquet"))
    if parquet is not None:
        print(f"wrote {parquet}", file=sys.stderr)
    return pd.DataFrame([asdict(r) for r in rows], columns=list(COLUMNS))


def _compare(paths: list[Path], suite_name: str | None, budgets_text: str | None, threshold: float, published: bool, out: Path | None, confidence: float) -> None:
    if not paths:
        raise CliError("--compare needs RUN_DIR or CSV arguments, e.g. ltlx eval --compare results/runs/zones/*")
    df, suite_name = load_suite_rows(paths, suite_name, "--tasks SUITE")
    budgets = None
    if budgets_text:
        try:
            budgets = [int(float(b)) for b in budgets_text.split(",") if b.strip()]
        except ValueError:
            raise CliError(f"--at {budgets_text!r}: expected comma-separated env-step budgets, e.g. 100000,500000") from None
    table_df = compare_table(df, budgets, threshold=threshold, confidence=confidence)
    console = Console(highlight=False)
    table = Table(title=f"suite {suite_name}: methods at matched env-step budgets ({confidence:.0%} intervals)", title_justify="left")
    for col in ("method", "budget", "evaluated at", "runs", "episodes", "success rate", "violation rate", "discounted return", f"steps to SR ≥ {threshold:g}"):
        table.add_column(col)
    for r in table_df.itertuples(index=False):
        table.add_row(
            r.method,
            f"{r.budget:,}",
            r.evaluated_at,
            str(r.runs),
            str(r.episodes),
            _ci(r.success_rate, r.success_rate_low, r.success_rate_high),
            _ci(r.violation_rate, r.violation_rate_low, r.violation_rate_high),
            _ci(r.discounted_return, r.discounted_return_low, r.discounted_return_high),
            "not reached" if math.isnan(r.steps_to_threshold) else f"{int(r.steps_to_threshold):,}",
        )
    console.print(table)
    console.print("intervals: Student-t over runs (seeds) with ≥ 2 runs, else over episodes (Wilson for rates)")
    if published:
        registry = load_registry()
        if suite_name in registry.suites:
            _print_published(console, registry.suites[suite_name])
    if out is not None:
        write_text_atomic(out, table_df.to_csv(index=False))
        print(f"wrote {out}", file=sys.stderr)


def eval_command(
    paths: list[Path] = typer.Argument(None, help="With --compare: run folders or evaluation CSVs to compare.", show_default=False),
    tasks: str | None = typer.Option(None, "--tasks", "-t", help="Task suite from experiments/: avoidance, chain, deepltl-finite, minigrid-unlock, toy."),
    runs: list[Path] = typer.Option([], "--run", "-r", help="Run folder to evaluate (repeatable). Default: the newest run of an experiment whose eval_suite is SUITE."),
    method: str | None = typer.Option(None, "--method", help="Evaluate a reference method that needs no run instead: random, oracle (toy only)."),
    episodes: int = typer.Option(20, "--episodes", "-n", min=1, help="Episodes per task (episode k of a task uses layout seed layout_seed + k)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the policy's own randomness; layouts come from the suite."),
    out: Path | None = typer.Option(None, "--out", "-o", help="CSV to append rows to (default RUN/eval/SUITE.stepN.csv, or results/eval/SUITE/METHOD-seedK.csv); with --compare, the table as CSV."),
    num_envs: int = typer.Option(8, "--num-envs", min=1, help="Sub-environments stepped together."),
    max_steps: int | None = typer.Option(None, "--max-steps", min=1, help="Step cap per episode below the env's time limit."),
    device: str = typer.Option("cpu", "--device", help="torch device for trained policies."),
    results: Path = typer.Option(Path("results"), "--results", help="Results folder that holds runs/."),
    compare: bool = typer.Option(False, "--compare", help="Compare the runs/CSVs given as arguments instead of evaluating."),
    at: str | None = typer.Option(None, "--at", help="With --compare: comma-separated env-step budgets (default: the largest budget all trained methods reached)."),
    threshold: float = typer.Option(0.8, "--threshold", help="With --compare: success rate for the 'steps to reach' column."),
    published: bool = typer.Option(True, "--published/--no-published", help="Also show published peer numbers for the suite (experiments/published/)."),
    confidence: float = typer.Option(0.95, "--confidence", min=0.5, max=0.999, help="Confidence level of the intervals."),
) -> None:
    """Evaluate trained runs (or a reference method) on a task suite: success, violation, discounted return.

    Every episode: compile the task formula for the env, let the policy plan and pursue it, and
    score it with eval's own automaton (success = accepting state, violation = rejecting state,
    otherwise failure at the time limit). One CSV row per episode; a summary table per task.
    """
    if compare:
        if runs or method:
            raise CliError("--compare takes run folders or CSVs as arguments, not --run/--method")
        _compare(list(paths or []), tasks, at, threshold, published, out, confidence)
        return
    if paths:
        raise CliError(f"unexpected argument {str(paths[0])!r}: pass runs with --run RUN_DIR (arguments are for --compare)")
    try:
        registry = load_registry()
    except ConfigError as err:
        raise CliError(str(err)) from None
    suite = _suite(registry, tasks)
    if method is not None and runs:
        raise CliError("give either --run RUN_DIR or --method, not both")
    console = Console(highlight=False)
    targets: list[tuple[TaskPolicy, Path, GoalSpace, dict]] = []
    try:
        if method is not None:
            policy = scripted_policy(method, suite.env, {}, seed)
            targets.append((policy, out or results / "eval" / suite.name / f"{method}-seed{seed}.csv", GoalSpace.FULL, {}))
        else:
            for run in runs or [_newest_run_for(registry, suite, results)]:
                policy, config = load_run_policy(run, device)
                if config.env.name != suite.env:
                    raise CliError(f"run {run} trained on env {config.env.name!r}, but suite {suite.name!r} is for env {suite.env!r}")
                path = out or run / "eval" / f"{suite.name}.step{policy.env_step}.csv"
                targets.append((policy, path, config.task_graph.goal_space, dict(config.env.kwargs)))
    except PolicyLoadError as err:
        raise CliError(str(err)) from None
    for policy, path, goal_space, env_kwargs in targets:
        rows = _evaluate_one(
            policy, suite, path, episodes=episodes, seed=seed, num_envs=num_envs, max_steps=max_steps,
            goal_space=goal_space, env_kwargs=env_kwargs, console=console,
        )  # fmt: skip
        header = f"{policy.method} · {policy.run} · seed {policy.seed} · {policy.env_step:,} env steps"
        _print_summary(console, rows, suite, header, confidence)
        print(f"wrote {path}", file=sys.stderr)
    if published:
        _print_published(console, suite)
    for _, path, _, _ in targets:
        print(path)
