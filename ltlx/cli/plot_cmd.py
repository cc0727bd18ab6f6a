"""`ltlx plot`: learning curves (Figures 3 and 4) from runs or eval CSVs; `--taskgraph` drawings."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from ltlx.cli.compile_cmd import OUT_SUFFIXES
from ltlx.cli.compile_cmd import _write_out as write_compiled  # the compile command's drawing, reused
from ltlx.cli.compiling import compile_or_explain, resolve_env, resolve_goal_space
from ltlx.cli.errors import CliError
from ltlx.config.registry import load_registry
from ltlx.config.strict import ConfigError

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def plot_command(
    paths: list[Path] = typer.Argument(None, help="Run folders (their eval/<suite>.csv learning curves) or evaluation CSVs.", show_default=False),
    metrics: list[str] = typer.Option([], "--metric", "-m", help="success_rate, violation_rate, discounted_return or accepting_visits (repeatable); default: success rate and discounted return (MiniGrid: success rate; infinite-horizon suites: accepting visits and violation rate)."),
    suite: str | None = typer.Option(None, "--suite", "-s", help="Plot this suite's rows (needed when the files hold several)."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Figure file (.png, .svg, .pdf). Default: RUN/figures/SUITE.png for one run folder, else results/figures/SUITE.png."),
    title: str | None = typer.Option(None, "--title", help="Figure title (default: the suite name)."),
    rendering: bool = typer.Option(True, "--rendering/--no-rendering", help="MiniGrid (Figure 4 style): draw the first layout beside the curve."),
    taskgraph: str | None = typer.Option(None, "--taskgraph", help="Instead of curves, draw the task graph of this formula (as `ltlx compile --out`)."),
    env: str | None = typer.Option(None, "--env", "-e", help="With --taskgraph: check propositions against this env (its aliases apply)."),
    goal_space: str = typer.Option("full", "--goal-space", "-g", help="With --taskgraph: the goal space (reach, reach+reach_neg, reach+maintain_neg, full)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the bootstrap resampling (bands are reproducible)."),
) -> None:
    """Draw learning curves: x = env steps, one line per method, mean over seeds with a 95 % bootstrap band.

    ZoneEnv suites get Figure 3's two panels (success rate, discounted return); MiniGrid gets
    Figure 4's layout rendering and success rate; infinite-horizon suites accepting visits per
    episode and the rejecting-sink (violation) rate. The last line printed is the figure's path.
    """
    if taskgraph is not None:
        if paths:
            raise CliError("--taskgraph draws one formula; it takes no RUN_DIR or CSV arguments")
        target = out or Path("results") / "figures" / "taskgraph.png"
        if target.suffix.lower() not in OUT_SUFFIXES:
            raise CliError(f"--out {target}: unsupported file type; use one of {', '.join(OUT_SUFFIXES)}")
        compiled = compile_or_explain(taskgraph, resolve_goal_space(goal_space), resolve_env(env), infinite=True)
        write_compiled(target, compiled)
        print(target)
        return
    if not paths:
        raise CliError("give RUN_DIR or CSV arguments (or --taskgraph FORMULA)")
    # pandas and matplotlib load only for curves, so `--help` and `--taskgraph` stay fast.
    from ltlx.cli.eval_files import load_suite_rows
    from ltlx.eval.aggregate import METRICS

    unknown = [m for m in metrics if m not in METRICS]
    if unknown:
        raise CliError(f"unknown metric {unknown[0]!r} (known: {', '.join(METRICS)})")
    if out is not None and out.suffix.lower() not in FIGURE_SUFFIXES:
        raise CliError(f"--out {out}: unsupported figure type; use one of {', '.join(FIGURE_SUFFIXES)}")
    df, suite = load_suite_rows(paths, suite, "--suite")
    from ltlx.eval.aggregate import has_visits

    if "accepting_visits" in metrics and not has_visits(df):
        raise CliError("--metric accepting_visits needs infinite-horizon episodes; these rows have none")

    from ltlx.plots.figures import save_figure, suite_figure

    registry_suite = None
    try:
        registry_suite = load_registry().suites.get(suite)
    except ConfigError:
        pass
    label = title if title is not None else f"suite {suite}"
    fig = suite_figure(df, registry_suite, metrics=metrics, title=label, rendering=rendering, seed=seed)
    if out is None:
        run_dirs = [p for p in paths if p.is_dir() and (p / "eval").is_dir()]
        base = run_dirs[0] if len(paths) == 1 and run_dirs else Path("results")
        out = base / "figures" / f"{suite}.png"
    save_figure(fig, out)
    print(f"plotted {df['method'].nunique()} method(s), {df['run'].nunique()} run(s), {len(df)} episodes", file=sys.stderr)
    print(out)
