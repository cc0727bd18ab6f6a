"""`ltlx train EXPERIMENT`: run the LTL explorer into a fresh run folder (or resume one).

The last line printed on stdout is the run folder's path; the rich progress display goes to stderr.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import typer
import yaml
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ltlx.cli.errors import CliError
from ltlx.config.registry import load_registry
from ltlx.config.run_dir import CONFIG_NAME, create_run_dir, load_run_config
from ltlx.config.schema import ExperimentConfig
from ltlx.config.strict import ConfigError, to_plain
from ltlx.files import write_text_atomic


def _preset_overrides(config: ExperimentConfig, preset: str) -> list[str]:
    if preset not in config.presets:
        known = ", ".join(sorted(config.presets)) or "none"
        raise CliError(f"experiment {config.name!r} has no preset {preset!r} (presets: {known})")
    return [f"{key}={json.dumps(_plain(value))}" for key, value in config.presets[preset].items()]


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def resolve_config(
    experiment: str, *, preset: str | None, overrides: list[str], seed: int | None, steps: int | None, device: str | None
) -> ExperimentConfig:
    """The registry entry with its preset, then --set overrides, then --seed/--steps/--device, re-validated."""
    extra = list(overrides)
    extra += [f"seed={seed}"] if seed is not None else []
    extra += [f"total_steps={steps}"] if steps is not None else []
    extra += [f"device={json.dumps(device)}"] if device is not None else []
    try:
        registry = load_registry()
        base = registry.experiment(experiment)
        preset_sets = _preset_overrides(base, preset) if preset else []
        config = registry.experiment(experiment, preset_sets + extra)
    except ConfigError as err:
        raise CliError(str(err)) from None
    if config.method not in TRAINABLE:
        raise CliError(
            f"experiment {experiment!r} runs method {config.method!r}, which `ltlx train` cannot train yet "
            f"(trainable: {', '.join(TRAINABLE)})"
        )
    return config


TRAINABLE = ("ltlx", "protogoal", "ltl2action", "gcrl-ltl")
"""Methods `ltlx train` runs; ltlx and protogoal (Proto-goal RL: the explorer with a bandit high
level) go through `train_explorer`, the others through their own loops."""
EXPLORER_METHODS = ("ltlx", "protogoal")


def suite_evaluator(config: ExperimentConfig, run_dir: Path) -> Callable[[int, Any], None] | None:
    """The learning-curve hook: every evaluation appends `config.eval_episodes` episodes of the
    experiment's suite to RUN/eval/<suite>.csv (flushed per row); evaluations already complete in
    the file (a resumed run) are skipped, so rows are never duplicated."""
    if config.eval_suite is None:
        return None
    from ltlx.eval.evaluate import evaluate_suite, make_eval_env
    from ltlx.eval.results_csv import EvalCsvWriter, curve_csv_path

    suite = load_registry().suite(config.eval_suite)
    writer = EvalCsvWriter(curve_csv_path(run_dir, suite.name))
    env = make_eval_env(suite.env, min(config.env.num_envs, config.eval_episodes), config.env.kwargs)

    def evaluate(env_step: int, policy: Any) -> None:
        if writer.complete(policy.run, suite.name, env_step, config.eval_episodes):
            return
        evaluate_suite(
            policy, suite, episodes=config.eval_episodes, seed=config.seed, goal_space=config.task_graph.goal_space,
            env_kwargs=config.env.kwargs, env=env, on_row=writer.append,
        )  # fmt: skip

    return evaluate


def _suite_summary(config: ExperimentConfig, run_dir: Path) -> Callable[[Any], dict[str, float]] | None:
    """For loops that log evaluations into their metrics rows (LTL2Action): run the suite hook, then
    summarise that evaluation's rows from the CSV (so a resumed run logs the same numbers)."""
    hook = suite_evaluator(config, run_dir)
    if hook is None:
        return None
    import pandas as pd

    from ltlx.eval.results_csv import curve_csv_path

    path = curve_csv_path(run_dir, str(config.eval_suite))

    def evaluate(policy: Any) -> dict[str, float]:
        hook(policy.env_step, policy)
        rows = pd.read_csv(path)
        rows = rows[rows["env_step"] == policy.env_step]
        return {
            "eval/success_rate": float(rows["success"].mean()),
            "eval/violation_rate": float(rows["violation"].mean()),
            "eval/discounted_return": float(rows["discounted_return"].mean()),
        }

    return evaluate


def _train_baseline(config: ExperimentConfig, run_dir: Path, resume: bool, progress: Callable[[int, Mapping[str, float]], None] | None) -> None:
    """LTL2Action and GCRL-LTL through the same run folders, CSVs and resume as the explorer."""
    from ltlx.envs.catalog import ENVS

    info = ENVS[config.env.name]
    common = dict(
        propositions=info.propositions, total_steps=config.total_steps, seed=config.seed, run_dir=run_dir,
        eval_every=config.eval_every, resume=resume, progress_fn=progress, device=config.device,
    )  # fmt: skip
    if config.method == "ltl2action":
        from ltlx.baselines.ltl2action.policy import LTL2ActionConfig
        from ltlx.train.ltl2action import make_task_env, train_ltl2action

        cfg = config.ltl2action or LTL2ActionConfig()
        # PPO's parallel envs are the experiment's sub-envs.
        cfg = dataclasses.replace(cfg, ppo=dataclasses.replace(cfg.ppo, num_envs=config.env.num_envs))
        env = make_task_env(info.gym_id, config.env.num_envs, **config.env.kwargs)
        train_ltl2action(env, cfg, evaluate=_suite_summary(config, run_dir), **common)
    else:
        import gymnasium as gym

        from ltlx.baselines.gcrl.policy import GCRLConfig
        from ltlx.train.gcrl import train_gcrl

        def vec() -> gym.vector.VectorEnv:
            kind = "vector_entry_point" if gym.spec(info.gym_id).vector_entry_point else "sync"
            return gym.make_vec(info.gym_id, num_envs=config.env.num_envs, vectorization_mode=kind, **config.env.kwargs)

        # GCRL-LTL trains reach(p) primitives without LTL; its metrics log their reach success, and
        # its learning curve on the LTL suite (plan + avoid with the live critic) goes to RUN/eval/.
        train_gcrl(
            vec(), config.gcrl or GCRLConfig(), eval_env=vec(), input_scale=info.observation_scale,
            task_hook=suite_evaluator(config, run_dir), **common,
        )  # fmt: skip


class _StepDisplay:
    """Progress for the baselines' loops: steps, SPS, ETA."""

    def __init__(self, total: int, console: Console) -> None:
        self.progress = Progress(
            TextColumn("[bold]train"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[sps]:>6.0f} SPS"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), console=console, refresh_per_second=4,
        )  # fmt: skip
        self.task = self.progress.add_task("train", total=total, sps=0.0)
        self.start, self.first = time.monotonic(), None

    def __enter__(self) -> _StepDisplay:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.__exit__(*exc)  # type: ignore[arg-type]

    def __call__(self, step: int, row: Mapping[str, float]) -> None:
        if self.first is None:
            self.first = step
        elapsed = time.monotonic() - self.start
        self.progress.update(self.task, completed=step, sps=(step - self.first) / elapsed if elapsed > 0 else 0.0)


class _Display:
    """The rich progress display: steps, SPS, ETA, the current hypothesis, recent success, plausible goals."""

    def __init__(self, total: int, console: Console, start: int) -> None:
        self.progress = Progress(
            TextColumn("[bold]train"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[sps]:>6.0f} SPS"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            TextColumn("\n  hypothesis [cyan]{task.fields[hyp]}[/cyan]   recent success {task.fields[succ]}   "
                       "plausible goals {task.fields[plausible]}/{task.fields[tracked]}   hypotheses sampled {task.fields[sampled]}"),
            console=console, refresh_per_second=4, transient=False,
        )  # fmt: skip
        self.task = self.progress.add_task("train", total=total, completed=start, sps=0.0, hyp="-", succ="-", plausible=0, tracked=0, sampled=0)
        self.last = 0.0

    def __enter__(self) -> _Display:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.__exit__(*exc)  # type: ignore[arg-type]

    def __call__(self, step: int, status: Mapping[str, Any]) -> None:
        now = time.monotonic()
        if now - self.last < 0.25 and step < status["total"]:
            return
        self.last = now
        succ = status["recent_success"]
        self.progress.update(
            self.task, completed=step, sps=float(status["sps"]), hyp=str(status["hypothesis"])[:60],
            succ="-" if succ != succ else f"{succ:.2f}", plausible=status["plausible_goals"],
            tracked=status["tracked_goals"], sampled=status["hypotheses_sampled"],
        )  # fmt: skip


def train_command(
    experiment: str = typer.Argument(None, help="Experiment name from experiments/*.yaml (zones, minigrid, toy); omit with --resume.", show_default=False),
    seed: int | None = typer.Option(None, "--seed", help="Override the experiment's seed."),
    steps: int | None = typer.Option(None, "--steps", help="Override total env steps (with --resume: extend the run to this many)."),
    device: str | None = typer.Option(None, "--device", help="torch device: cpu, cuda or cuda:N."),
    overrides: list[str] = typer.Option([], "--set", help="Override a config key, e.g. --set explorer.tau_reachable=0.2 (re-validated)."),
    preset: str | None = typer.Option(None, "--preset", help="Apply a named override set of the experiment first, e.g. quick."),
    resume: Path | None = typer.Option(None, "--resume", help="Continue the killed or finished run in RUN_DIR from its last checkpoint."),
    results: Path = typer.Option(Path("results"), "--results", help="Results folder; runs go to RESULTS/runs/EXPERIMENT/..."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress display."),
) -> None:
    """Train an experiment: the LTL explorer (§3.2) or a baseline (protogoal, ltl2action, gcrl-ltl).

    The explorer hypothesises formulas, plans on their task graphs and pursues their edge goals.

    Writes config.resolved.yaml, run.json (versions, git commit), metrics.csv, goals.csv,
    hypotheses.csv, checkpoint.pt and policy.pt into the run folder; prints its path last.
    """
    from ltlx.train.explore import ConfigMismatch, train_explorer  # torch and the envs load only when training

    if resume is not None:
        if experiment is not None or overrides or preset or seed is not None or device is not None:
            raise CliError("--resume RUN_DIR continues a run with its own config; only --steps may change it")
        try:
            config = load_run_config(resume)
        except ConfigError as err:
            raise CliError(str(err)) from None
        if steps is not None:
            if steps < config.total_steps:
                raise CliError(f"--steps {steps} is fewer than the run's {config.total_steps}")
            config = dataclasses.replace(config, total_steps=steps)
            write_text_atomic(resume / CONFIG_NAME, yaml.safe_dump(to_plain(config), sort_keys=False))
        run_dir = resume
    else:
        if experiment is None:
            raise CliError("name an EXPERIMENT (see `ltlx experiments`) or pass --resume RUN_DIR")
        config = resolve_config(experiment, preset=preset, overrides=overrides, seed=seed, steps=steps, device=device)
        run_dir = create_run_dir(results, config, argv=["ltlx", *sys.argv[1:]])
    console = Console(stderr=True)
    start = 0
    if config.method not in EXPLORER_METHODS:
        if config.method not in TRAINABLE:
            raise CliError(f"run {run_dir} has method {config.method!r}, which `ltlx train` cannot train yet")
        if quiet:
            _train_baseline(config, run_dir, resume is not None, None)
        else:
            with _StepDisplay(config.total_steps, console) as display:
                _train_baseline(config, run_dir, resume is not None, display)
        print(run_dir)
        return
    evaluator = suite_evaluator(config, run_dir)
    try:
        if quiet:
            train_explorer(config, run_dir=run_dir, resume=resume is not None, evaluator=evaluator)
        else:
            with _Display(config.total_steps, console, start) as display:
                train_explorer(config, run_dir=run_dir, resume=resume is not None, progress=display, evaluator=evaluator)
    except ConfigMismatch as err:
        raise CliError(str(err)) from None
    print(run_dir)
