"""`ltlx plot`: learning curves (Figures 3 and 4) from runs or eval CSVs; `--taskgraph` drawings."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ltlx.cli.compile_cmd import OUT_SUFFIXES
from ltlx.cli.compile_cmd import _write_out as write_compiled  # the compile command's drawing, reused
from ltlx.cli.compiling import compile_or_explain, resolve_env, resolve_goal_space
from ltlx.cli.errors import CliError
from ltlx.config.registry import load_registry
from ltlx.config.strict import ConfigError
from ltlx.files import atomic_path

if TYPE_CHECKING:
    import numpy as np

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def _rendering(suite_name: str) -> np.ndarray | None:
    """The MiniGrid layout of the suite's first task, rendered (Figure 4's left panel)."""
    try:
        registry = load_registry()
    except ConfigError:
        return None
    suite = registry.suites.get(suite_name)
    if suite is None:
        return None
    import gymnasium as gym
    import numpy as np

    import ltlx.envs.registry  # noqa: F401  (registers the ids)
    from ltlx.envs.catalog import env_info

    env = gym.make(env_info(suite.env).gym_id, render_mode="rgb_array")
    try:
        env.reset(seed=suite.tasks[0].layout_seed)
        frame = env.render()
    finally:
        env.close()
    return np.asarray(frame) if frame is not None else None


def _save(fig: object, out: Path) -> None:
    import matplotlib.figure

    assert isinstance(fig, matplotlib.figure.Figure)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format=out.suffix.lstrip(".").lower(), dpi=150, bbox_inches="tight")


def plot_command(
    paths: list[Path] = typer.Argument(None, help="Run folders (their eval/<suite>.csv learning curves) or evaluation CSVs.", show_default=False),
    metrics: list[str] = typer.Option([], "--metric", "-m", help="success_rate, violation_rate or discounted_return (repeatable); default: success rate and discounted return (MiniGrid: success rate)."),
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
    Figure 4's layout rendering and success rate. The last line printed is the figure's path.
    """
    if taskgraph is not None:
        if paths:
            raise CliError("--taskgraph draws one formula; it takes no RUN_DIR or CSV arguments")
        target = out or Path("results") / "figures" / "taskgraph.png"
        if target.suffix.lower() not in OUT_SUFFIXES:
            raise CliError(f"--out {target}: unsupported file type; use one of {', '.join(OUT_SUFFIXES)}")
        compiled = compile_or_explain(taskgraph, resolve_goal_space(goal_space), resolve_env(env))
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

    from ltlx.plots.curves import plot_learning_curves, plot_minigrid_figure

    registry_suite = None
    try:
        registry_suite = load_registry().suites.get(suite)
    except ConfigError:
        pass
    minigrid = registry_suite is not None and registry_suite.env == "minigrid"
    label = title if title is not None else f"suite {suite}"
    if minigrid and not metrics:
        fig = plot_minigrid_figure(df, rendering=_rendering(suite) if rendering else None, title=label, seed=seed)
    else:
        chosen = tuple(metrics) if metrics else ("success_rate", "discounted_return")
        fig = plot_learning_curves(df, metrics=chosen, title=label, seed=seed)
    if out is None:
        run_dirs = [p for p in paths if p.is_dir() and (p / "eval").is_dir()]
        base = run_dirs[0] if len(paths) == 1 and run_dirs else Path("results")
        out = base / "figures" / f"{suite}.png"
    _save(fig, out)
    print(f"plotted {df['method'].nunique()} method(s), {df['run'].nunique()} run(s), {len(df)} episodes", file=sys.stderr)
    print(out)
