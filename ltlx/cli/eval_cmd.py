"""`ltlx eval`: evaluate runs (or a reference method) on a task suite; compare methods side by side."""

from __future__ import annotations

import math
import sys
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.console import Console

from ltlx.cli.errors import CliError
from ltlx.cli.output import OutputFormat, print_json, table
from ltlx.cli.output import console as output_console
from ltlx.cli.progress import progress_reporter
from ltlx.config.registry import Registry, load_registry
from ltlx.config.run_dir import newest_run
from ltlx.config.schema import TaskSuite
from ltlx.config.strict import ConfigError
from ltlx.envs.catalog import env_info
from ltlx.eval.reference import load_published, published_for_suite, published_per_task
from ltlx.eval.results_csv import (
    ALL_COLUMNS,
    COLUMNS,
    EpisodeRow,
    EvalCsvError,
    EvalCsvWriter,
    checkpoint_csv_path,
    read_eval_csv,
    write_parquet,
)
from ltlx.files import write_text_atomic
from ltlx.taskgraph.goals import GoalSpace

# pandas, torch, gymnasium and Spot load inside the functions that evaluate or aggregate, so
# `ltlx --help` and `ltlx eval --help` stay fast.
if TYPE_CHECKING:
    import pandas as pd

    from ltlx.eval.protocol import EpisodeObserver, TaskPolicy


def _suite(registry: Registry, name: str | None) -> TaskSuite:
    if name is None:
        raise CliError(f"--tasks SUITE is required (suites: {', '.join(sorted(registry.suites))})")
    try:
        return registry.suite(name)
    except ConfigError as err:
        raise CliError(str(err)) from None


def _newest_run_for(registry: Registry, suite: TaskSuite, results: Path) -> Path:
    from ltlx.eval.loaders import scripted_methods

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


PER_TASK_MIN_EPISODES = 5
"""Per-task rows are shown by default only when every task has this many episodes (fewer: the
per-task intervals are too wide to say anything, and they would bury the overall row)."""


def _summary_records(rows: pd.DataFrame, confidence: float) -> list[dict]:
    """summary_table's rows (per task, then "overall") as plain dicts."""
    from ltlx.eval.aggregate import summary_table

    return summary_table(rows, confidence=confidence).to_dict(orient="records")


def _print_summary(console: Console, records: list[dict], suite: TaskSuite, header: str, confidence: float, per_task: bool) -> None:
    *tasks, overall = records
    infinite = "accepting_visits" in overall
    columns = ("task", "episodes", "success rate", "violation rate", "discounted return", "steps (successes)")
    if infinite:
        columns = ("task", "episodes", "accepting visits", "rejecting sink rate", "success rate")
    shown = [overall] + (tasks if per_task else [])
    t = table(f"{header} — suite {suite.name} (γ = {suite.gamma:g}), {confidence:.0%} intervals", columns, right=columns[1:])
    for i, r in enumerate(shown):
        if i == 1:
            t.add_section()
        name = f"[bold]{r['task']}[/bold]" if i == 0 else r["task"]
        success = _ci(r["success_rate"], r["success_low"], r["success_high"])
        violation = _ci(r["violation_rate"], r["violation_low"], r["violation_high"])
        if infinite:
            visits = r.get("accepting_visits", math.nan)
            t.add_row(name, str(r["episodes"]), _ci(visits, r.get("visits_low", math.nan), r.get("visits_high", math.nan)), violation, success)
            continue
        t.add_row(
            name,
            str(r["episodes"]),
            success,
            violation,
            _ci(r["discounted_return"], r["return_low"], r["return_high"]),
            "—" if math.isnan(r["mean_steps_success"]) else f"{r['mean_steps_success']:.1f}",
        )
    console.print(t)
    if infinite:
        console.print(
            "infinite-horizon tasks: accepting visits per episode (Student-t interval) within the horizon; rejecting sink: "
            "every run rejected (Wilson); success: ≥ 1 visit and no sink at the horizon"
        )
    else:
        console.print("rates: Wilson score intervals over episodes; discounted return R·γ^(T−1) (R = +1/−1/0): Student-t interval")
    if not per_task:
        console.print(f"{len(tasks)} tasks; per-task rows with --per-task (shown by default from {PER_TASK_MIN_EPISODES} episodes per task)")


def _published_records(suite: TaskSuite) -> list[dict]:
    """Suite-level published numbers; for accepting visits per task (their scales differ by task)."""
    names = [t.name for t in suite.tasks]
    try:
        published = load_published()
        summary = published_for_suite(published, names)
        per_task = published_per_task(published, names, "accepting_visits")
    except (OSError, ValueError):
        return []
    if not per_task.empty:
        return per_task.to_dict(orient="records")
    return summary.drop(columns="accepting_visits").to_dict(orient="records")


def _print_published(console: Console, suite: TaskSuite) -> None:
    records = _published_records(suite)
    if not records:
        return
    title = f"published (different code, env implementation and budget; not ltlx runs) — {suite.name}"
    if "suite_task" in records[0]:
        t = table(title + ": accepting visits per episode", ("task", "method", "accepting visits", "published formula"))
        for r in records:
            t.add_row(r["suite_task"], f"{r['method']} (published)", f"{r['mean']:.3f} ± {r['std']:.3f} (n={r['n_seeds']})", r["task"])
        console.print(t)
        console.print(f"source: {records[0]['source']}")
        return
    columns = ("method", "tasks", "success rate", "steps (successes)", "source")
    t = table(title, columns)
    for r in records:
        t.add_row(f"{r['method']} (published)", str(r["tasks"]), f"{r['success_rate']:.3f}", f"{r['mean_steps_success']:.1f}", r["source"])
    console.print(t)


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
    exclusive: bool,
    env_kwargs: dict,
    console: Console,
    observer: EpisodeObserver | None = None,
) -> pd.DataFrame:
    import pandas as pd

    from ltlx.eval.evaluate import SuiteCompileError, evaluate_suite

    total = episodes * len(suite.tasks)
    skipped = 0
    try:
        writer = EvalCsvWriter(out)
    except EvalCsvError as err:
        raise CliError(str(err)) from None
    label = f"eval {policy.method} {policy.run} @ {policy.env_step:,} steps"
    done = successes = 0
    with writer, progress_reporter(total, label, console=output_console(stderr=True), fields=("success",), unit="episodes", transient=True) as report:

        def on_row(row: EpisodeRow) -> None:
            nonlocal skipped, done, successes
            skipped += not writer.append(row)
            done, successes = done + 1, successes + bool(row.success)
            report(done, {"success": successes / done})

        try:
            rows = evaluate_suite(
                policy,
                suite,
                episodes=total,
                seed=seed,
                num_envs=num_envs,
                max_steps=max_steps,
                goal_space=goal_space,
                exclusive=exclusive,
                env_kwargs=env_kwargs,
                on_row=on_row,
                observer=observer,
            )
        except SuiteCompileError as err:
            raise CliError(str(err)) from None
    if skipped:
        print(f"{skipped} of {total} rows were already in {out} (same run, suite, env_step, episode) and were kept", file=sys.stderr)
    parquet = write_parquet(read_eval_csv(out), out.with_suffix(".parquet"))
    if parquet is not None:
        print(f"wrote {parquet}", file=sys.stderr)
    return pd.DataFrame([asdict(r) for r in rows], columns=list(ALL_COLUMNS if any(r.infinite for r in rows) else COLUMNS))


def _compare(paths: list[Path], suite_name: str | None, budgets_text: str | None, threshold: float, published: bool, out: Path | None, confidence: float) -> None:
    from ltlx.cli.eval_files import load_suite_rows
    from ltlx.eval.aggregate import compare_table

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
    console = output_console()
    print_comparison(console, table_df, suite_name, threshold, confidence)
    if published:
        registry = load_registry()
        if suite_name in registry.suites:
            _print_published(console, registry.suites[suite_name])
    if out is not None:
        write_text_atomic(out, table_df.to_csv(index=False))
        print(f"wrote {out}", file=sys.stderr)


def print_comparison(console: Console, table_df: pd.DataFrame, suite_name: str, threshold: float, confidence: float, title: str | None = None) -> None:
    """`compare_table`'s rows as the `--compare` table (also the sweep's comparison)."""
    columns = ("method", "budget", "evaluated at", "runs", "episodes", "success rate", "violation rate", "discounted return", f"steps to SR ≥ {threshold:g}")
    visits = "accepting_visits" in table_df.columns  # infinite-horizon rows: accepting visits per episode
    if visits:
        columns = (*columns[:5], "accepting visits", *columns[5:])
    t = table(title or f"suite {suite_name}: methods at matched env-step budgets ({confidence:.0%} intervals)", columns)
    for r in table_df.itertuples(index=False):
        cells = [
            r.method,
            f"{r.budget:,}",
            r.evaluated_at,
            str(r.runs),
            str(r.episodes),
            _ci(r.success_rate, r.success_rate_low, r.success_rate_high),
            _ci(r.violation_rate, r.violation_rate_low, r.violation_rate_high),
            _ci(r.discounted_return, r.discounted_return_low, r.discounted_return_high),
            "not reached" if math.isnan(r.steps_to_threshold) else f"{int(r.steps_to_threshold):,}",
        ]
        if visits:
            cells.insert(5, _ci(r.accepting_visits, r.accepting_visits_low, r.accepting_visits_high))
        t.add_row(*cells)
    console.print(t)
    console.print("intervals: Student-t over runs (seeds) with ≥ 2 runs, else over episodes (Wilson for rates)")


GRAPH_RULE = "task_graph.exclusive"
"""A --set key that is not an explorer rule: plan on task graphs read under the env's exclusive
propositions (`TaskGraphConfig.exclusive`), the same weights."""
LEARNER_RULES = ("agent.dqn.loop_guard", "agent.dqn.self_loop_guard")
"""--set keys that change how a Double DQN learner acts, the same weights (`DQNConfig`)."""


def _evaluation_rules(items: list[str], method: str | None, out: Path | None) -> dict[str, object]:
    """--set explorer.RULE=VALUE (and task_graph.exclusive=BOOL) items as {rule: YAML value}, names
    and types checked (ranges are checked when a run's explorer takes them)."""
    import yaml

    from ltlx.explorer.policy import evaluation_rules

    if not items:
        return {}
    if method is not None:
        raise CliError("--set changes how a trained ltlx run evaluates; it does not apply to --method")
    if out is None:
        raise CliError("--set needs --out: rows evaluated under other rules must not join the run's default evaluation file")
    parsed: dict[str, object] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip() or not text.strip():
            raise CliError(f"--set {item!r}: expected explorer.RULE=VALUE, e.g. explorer.forced_edges=false")
        try:
            parsed[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError:
            raise CliError(f"--set {item!r}: the value is not a YAML scalar") from None
    graph = {}
    for key in (GRAPH_RULE, *LEARNER_RULES):
        if key in parsed:
            value = parsed.pop(key)
            if not isinstance(value, bool):
                raise CliError(f"--set: {key}: expected true or false, got {value!r}")
            graph[key] = value
    try:
        return evaluation_rules(parsed) | graph
    except ValueError as err:
        raise CliError(f"--set: {err}") from None


def _apply_rules(policy: TaskPolicy, rules: dict[str, object], run: Path) -> None:
    """Evaluate an ltlx run's explorer under `rules`; its rows name them in the method column
    (`ltlx[forced_edges=false]`), so that comparisons keep them apart from the default's."""
    import dataclasses

    from ltlx.agents.dqn import DQNAgent
    from ltlx.explorer.policy import LtlxTaskPolicy, apply_evaluation_rules

    if not isinstance(policy, LtlxTaskPolicy):
        raise CliError(f"--set: run {run} is a {policy.method} run; evaluation rules apply to ltlx runs")
    try:
        apply_evaluation_rules(policy.explorer, {k: v for k, v in rules.items() if k != GRAPH_RULE and k not in LEARNER_RULES})
    except ValueError as err:
        raise CliError(f"--set: {err}") from None
    learner = {k.removeprefix("agent.dqn."): v for k, v in rules.items() if k in LEARNER_RULES}
    if learner:
        agent = policy.agent
        if not isinstance(agent, DQNAgent):
            raise CliError(f"--set: {', '.join(f'agent.dqn.{k}' for k in learner)} applies to a Double DQN learner; run {run} has {type(agent).__name__}")
        agent.config = dataclasses.replace(agent.config, **learner)
    named = {k.removeprefix("task_graph.").removeprefix("agent."): v for k, v in rules.items()}
    policy.method = f"{policy.method}[{','.join(f'{k}={_yaml_text(v)}' for k, v in named.items())}]"


def _yaml_text(value: object) -> str:
    return "null" if value is None else str(value).lower() if isinstance(value, bool) else str(value)


def eval_command(
    paths: list[Path] = typer.Argument(None, help="With --compare: run folders or evaluation CSVs to compare.", show_default=False),
    tasks: str | None = typer.Option(None, "--tasks", "-t", help="Task suite from experiments/: avoidance, chain, deepltl-finite, generalization, infinite, deepltl-infinite, blocked, minigrid-unlock, toy."),
    runs: list[Path] = typer.Option([], "--run", "-r", help="Run folder to evaluate (repeatable). Default: the newest run of an experiment whose eval_suite is SUITE."),
    method: str | None = typer.Option(None, "--method", help="Evaluate a reference method that needs no run instead: random, oracle (toy, zones, zones-deepltl)."),
    episodes: int = typer.Option(20, "--episodes", "-n", min=1, help="Episodes per task (episode k of a task uses layout seed layout_seed + k)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the policy's own randomness; layouts come from the suite."),
    out: Path | None = typer.Option(None, "--out", "-o", help="CSV to append rows to (default RUN/eval/SUITE.stepN.csv, or results/eval/SUITE/METHOD-seedK.csv); with --compare, the table as CSV."),
    num_envs: int = typer.Option(8, "--num-envs", min=1, help="Sub-environments stepped together."),
    max_steps: int | None = typer.Option(None, "--max-steps", min=1, help="Step cap per episode below the env's time limit."),
    device: str = typer.Option("cpu", "--device", help="torch device for trained policies."),
    results: Path = typer.Option(Path("results"), "--results", envvar="LTLX_RESULTS", help="Results folder that holds runs/ ($LTLX_RESULTS if set)."),
    compare: bool = typer.Option(False, "--compare", help="Compare the runs/CSVs given as arguments instead of evaluating."),
    at: str | None = typer.Option(None, "--at", help="With --compare: comma-separated env-step budgets (default: the largest budget all trained methods reached)."),
    threshold: float = typer.Option(0.8, "--threshold", help="With --compare: success rate for the 'steps to reach' column."),
    published: bool = typer.Option(True, "--published/--no-published", help="Also show published peer numbers for the suite (the registry's published/ CSVs)."),
    confidence: float = typer.Option(0.95, "--confidence", min=0.5, max=0.999, help="Confidence level of the intervals."),
    per_task: bool | None = typer.Option(None, "--per-task/--overall-only", help=f"Per-task summary rows (default: only when every task has ≥ {PER_TASK_MIN_EPISODES} episodes).", show_default=False),
    fmt: OutputFormat = typer.Option(OutputFormat.table, "--format", help="table, or json: one object with each evaluation's overall and per-task summary and its CSV path."),
    draw: Path | None = typer.Option(None, "--draw", metavar="DIR", help="ZoneEnv suites: draw every episode that did not succeed, the layout from above and the path coloured by the goal pursued, as DIR/TASK-epNNNN-OUTCOME.png (with several runs, DIR/RUN/...)."),
    draw_all: bool = typer.Option(False, "--draw-all", help="With --draw: draw the successful episodes too."),
    rules: list[str] = typer.Option([], "--set", metavar="explorer.RULE=VALUE", help="Evaluate a trained ltlx run under another evaluation rule, same weights (repeatable): explorer.eval_retries, eval_epsilon, forced_edges, stay_goal (maintain or reach), next_goal (false: a learner that reads the next goal gets none), mastered_controllable (the plans' proof rule), tau_proven, eval_last_resort (where nothing else reaches acceptance, plan over goals pruned on no positive evidence); task_graph.exclusive (plan knowing which propositions never hold together, ZoneEnv's zones); agent.dqn.loop_guard and agent.dqn.self_loop_guard (a Double DQN learner's guards against repeating actions that went nowhere); needs --out; the rows' method names the rules."),
) -> None:
    """Evaluate trained runs (or a reference method) on a task suite: success, violation, discounted return.

    Every episode: compile the task formula for the env, let the policy plan and pursue it, and
    score it with eval's own automaton (success = accepting state, violation = rejecting state,
    otherwise failure at the time limit). Infinite-horizon tasks (GF, FG, ...) run to the horizon
    and are scored by accepting visits and rejecting sinks (two more CSV columns). One CSV row per
    episode; the summary shows the overall rates first, per-task rows with --per-task. The last
    lines printed are the CSV paths.
    """
    from ltlx.cli.compiling import check_device
    from ltlx.eval.episode_pictures import ZonePathPictures, can_draw
    from ltlx.eval.loaders import PolicyLoadError, load_run_policy, scripted_policy

    check_device(device)
    if draw_all and draw is None:
        raise CliError("--draw-all needs --draw DIR")
    if compare:
        if draw is not None:
            raise CliError("--draw is for evaluations; --compare reads rows that are already evaluated")
        if rules:
            raise CliError("--set is for evaluations; --compare reads rows that are already evaluated")
        if runs or method:
            raise CliError("--compare takes run folders or CSVs as arguments, not --run/--method")
        if fmt is OutputFormat.json:
            raise CliError("--format json is for evaluations; --compare writes its table as CSV with --out")
        _compare(list(paths or []), tasks, at, threshold, published, out, confidence)
        return
    if paths:
        raise CliError(f"unexpected argument {str(paths[0])!r}: pass runs with --run RUN_DIR (arguments are for --compare)")
    try:
        registry = load_registry()
    except ConfigError as err:
        raise CliError(str(err)) from None
    suite = _suite(registry, tasks)
    if draw is not None and not can_draw(suite.env):
        raise CliError(f"--draw draws ZoneEnv episodes; suite {suite.name!r} runs on {suite.env!r}")
    if method is not None and runs:
        raise CliError("give either --run RUN_DIR or --method, not both")
    overrides = _evaluation_rules(rules, method, out)
    console = output_console()
    targets: list[tuple[TaskPolicy, Path, GoalSpace, bool, dict]] = []
    try:
        if method is not None:
            policy = scripted_policy(method, suite.env, {}, seed)
            targets.append((policy, out or results / "eval" / suite.name / f"{method}-seed{seed}.csv", GoalSpace.FULL, False, {}))
        else:
            for run in runs or [_newest_run_for(registry, suite, results)]:
                policy, config = load_run_policy(run, device)
                if overrides:
                    _apply_rules(policy, overrides, run)
                if config.env.name != suite.env:
                    raise CliError(f"run {run} trained on env {config.env.name!r}, but suite {suite.name!r} is for env {suite.env!r}")
                path = out or checkpoint_csv_path(run, suite.name, policy.env_step)
                exclusive = bool(overrides.get(GRAPH_RULE, config.task_graph.exclusive))
                if exclusive:
                    try:
                        env_info(suite.env).exclusive_groups()
                    except ValueError as err:
                        raise CliError(f"--set {GRAPH_RULE}=true: {err}") from None
                targets.append((policy, path, config.task_graph.goal_space, exclusive, dict(config.env.kwargs)))
    except PolicyLoadError as err:
        raise CliError(str(err)) from None
    evaluations = []
    for policy, path, goal_space, exclusive, env_kwargs in targets:
        pictures = None
        if draw is not None:
            pictures = ZonePathPictures(draw / policy.run if len(targets) > 1 else draw, policy, every=draw_all)
        rows = _evaluate_one(
            policy, suite, path, episodes=episodes, seed=seed, num_envs=num_envs, max_steps=max_steps,
            goal_space=goal_space, exclusive=exclusive, env_kwargs=env_kwargs, console=console, observer=pictures,
        )  # fmt: skip
        if pictures is not None:
            print(f"drew {len(pictures.written)} episodes in {pictures.folder}", file=sys.stderr)
        records = _summary_records(rows, confidence)
        evaluations.append({
            "method": policy.method, "run": policy.run, "seed": policy.seed, "env_step": policy.env_step, "csv": str(path),
            "overall": records[-1], "tasks": records[:-1],
        })  # fmt: skip
        if fmt is OutputFormat.table:
            header = f"{policy.method} · {policy.run} · seed {policy.seed} · {policy.env_step:,} env steps"
            show_tasks = per_task if per_task is not None else episodes >= PER_TASK_MIN_EPISODES
            _print_summary(console, records, suite, header, confidence, show_tasks)
    if fmt is OutputFormat.json:
        print_json({"suite": suite.name, "gamma": suite.gamma, "confidence": confidence, "evaluations": evaluations,
                    "published": _published_records(suite) if published else []})  # fmt: skip
        return
    if published:
        _print_published(console, suite)
    for _, path, *_ in targets:
        print(path)
