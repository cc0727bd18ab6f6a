"""`ltlx train EXPERIMENT`: train an experiment of the registry into a fresh run folder (or resume one).

The last line printed on stdout is the run folder's path; progress goes to stderr (a live display
on a terminal, a plain line every few seconds in a log).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import typer
import yaml
from rich.console import Console

from ltlx.cli.errors import CliError
from ltlx.config.registry import load_registry
from ltlx.config.run_dir import (
    CONFIG_NAME,
    create_run_dir,
    fork_run_dir,
    load_run_config,
    logged_steps,
    record_fork,
    record_resume,
)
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
    extra = _with_flags(overrides, seed=seed, steps=steps, device=device)
    from ltlx.cli.compiling import check_run_config

    try:
        registry = load_registry()
        base = registry.experiment(experiment)
        preset_sets = _preset_overrides(base, preset) if preset else []
        config = registry.experiment(experiment, preset_sets + extra)
    except ConfigError as err:
        raise CliError(str(err)) from None
    # the suite's formulas, the env's kwargs and the device, before a run folder exists
    check_run_config(config, registry.suites, str(registry.sources[f"experiments/{experiment}"]))
    return config


def _with_flags(overrides: list[str], *, seed: int | None, steps: int | None, device: str | None) -> list[str]:
    """--set overrides followed by those that --seed, --steps and --device stand for."""
    extra = list(overrides)
    extra += [f"seed={seed}"] if seed is not None else []
    extra += [f"total_steps={steps}"] if steps is not None else []
    extra += [f"device={json.dumps(device)}"] if device is not None else []
    return extra


def suite_evaluator(config: ExperimentConfig, run_dir: Path) -> Callable[[int, Any], None] | None:
    """The learning-curve hook: every evaluation appends `config.eval_episodes` episodes of each of
    the experiment's suites to RUN/eval/<suite>.csv (flushed per row); evaluations already complete
    in a file (a resumed run) are skipped, so rows are never duplicated."""
    if not config.eval_suites:
        return None
    from ltlx.envs.vector import make_vector_env
    from ltlx.eval.evaluate import evaluate_suite
    from ltlx.eval.results_csv import EvalCsvWriter, curve_csv_path

    registry = load_registry()
    suites = [registry.suite(name) for name in config.eval_suites]
    writers = {suite.name: EvalCsvWriter(curve_csv_path(run_dir, suite.name)) for suite in suites}
    env = make_vector_env(suites[0].env, min(config.env.num_envs, config.eval_episodes), config.env.kwargs)

    def evaluate(env_step: int, policy: Any) -> None:
        for suite in suites:
            writer = writers[suite.name]
            if writer.complete(policy.run, suite.name, env_step, config.eval_episodes):
                continue
            evaluate_suite(
                policy, suite, episodes=config.eval_episodes, seed=config.seed, goal_space=config.task_graph.goal_space,
                exclusive=config.task_graph.exclusive, env_kwargs=config.env.kwargs, env=env, on_row=writer.append,
            )  # fmt: skip

    return evaluate


class _Progress:
    """The engine's progress callback on the shared reporter (rich on a terminal, plain lines in a
    log): the method's status fields are read at most every quarter second."""

    def __init__(self, report: Any) -> None:
        self.report, self.last = report, -1.0

    def __call__(self, step: int, status: Callable[[], Mapping[str, Any]]) -> None:
        now = time.monotonic()
        if now - self.last >= 0.25:
            self.last = now
            self.report(step, status())
        else:
            self.report(step)


def train_command(
    experiment: str = typer.Argument(None, help="Experiment name from the registry (`ltlx experiments` lists them: zones, minigrid, toy, ...); omit with --resume.", show_default=False),
    seed: int | None = typer.Option(None, "--seed", help="Override the experiment's seed."),
    steps: int | None = typer.Option(None, "--steps", help="Override total env steps (with --resume: extend the run to this many)."),
    device: str | None = typer.Option(None, "--device", help="torch device: cpu, cuda or cuda:N."),
    overrides: list[str] = typer.Option([], "--set", help="Override a config key, e.g. --set explorer.tau_reachable=0.2 (re-validated)."),
    preset: str | None = typer.Option(None, "--preset", help="Apply a named override set of the experiment first, e.g. quick."),
    resume: Path | None = typer.Option(None, "--resume", help="Continue the killed or finished run in RUN_DIR from its last checkpoint."),
    fork: Path | None = typer.Option(None, "--fork", help="Continue a copy of the run in RUN_DIR from its last checkpoint under changed settings (--set) in a new run folder; RUN_DIR is left as it is."),
    results: Path = typer.Option(Path("results"), "--results", envvar="LTLX_RESULTS", help="Results folder; runs go to RESULTS/runs/EXPERIMENT/... ($LTLX_RESULTS if set)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress display."),
) -> None:
    """Train an experiment: the LTL explorer (§3.2) or a baseline (protogoal, ltl2action, gcrl-ltl).

    The explorer hypothesises formulas, plans on their task graphs and pursues their edge goals.
    Every method runs on the same engine: seeded chunks, atomic checkpoints, CSV logs, resume.

    Writes config.resolved.yaml, run.json (versions, git commit), metrics.csv (and, for the
    explorer methods, goals.csv and hypotheses.csv), eval/SUITE.csv, checkpoint.pt and the
    evaluation policy into the run folder; prints its path last.

    --fork RUN_DIR --set KEY=VALUE: a new run folder that goes on from RUN_DIR's checkpoint with
    changed settings, so an intervention and the plain continuation (--resume) start from the
    same weights, replay and explorer state; run.json's forked_from names the source and step.
    """
    from ltlx.cli.compiling import check_device
    from ltlx.cli.progress import progress_reporter
    from ltlx.train.checkpoint import CHECKPOINT_NAME  # torch and the envs load only when training

    copied, forked_at = None, 0
    if fork is not None:
        if resume is not None or experiment is not None or preset or seed is not None:
            raise CliError("--fork RUN_DIR continues a copy of a run; only --set, --steps and --device may change it")
        config, run_dir, forked_at = _fork(fork, results, overrides, steps, device)
        copied = (run_dir / CHECKPOINT_NAME).stat().st_mtime_ns
    elif resume is not None:
        if experiment is not None or overrides or preset or seed is not None or device is not None:
            raise CliError("--resume RUN_DIR continues a run with its own config; only --steps may change it")
        try:
            config = load_run_config(resume)
        except ConfigError as err:
            raise CliError(str(err)) from None
        check_device(config.device)
        if steps is not None:
            if steps < config.total_steps:
                raise CliError(f"--steps {steps} is fewer than the run's {config.total_steps}")
            _check_resumable(resume)  # before the run's config is rewritten
            config = dataclasses.replace(config, total_steps=steps)
            write_text_atomic(resume / CONFIG_NAME, yaml.safe_dump(to_plain(config), sort_keys=False))
        run_dir = resume
    else:
        if experiment is None:
            raise CliError("name an EXPERIMENT (see `ltlx experiments`) or pass --resume RUN_DIR")
        config = resolve_config(experiment, preset=preset, overrides=overrides, seed=seed, steps=steps, device=device)
        run_dir = create_run_dir(results, config, argv=["ltlx", *sys.argv[1:]])
    fields = ("success", "hypothesis", "plausible goals", "hypotheses", "updates")
    continues = resume is not None or fork is not None
    # a fork's copied logs may run past its checkpoint (the source trained on): it starts there
    resumed_from = forked_at if fork is not None else logged_steps(run_dir) if resume is not None else 0
    try:
        if quiet:
            _train(config, run_dir, continues, None)
        else:
            with progress_reporter(config.total_steps, f"train {config.name}", console=Console(stderr=True), fields=fields,
                                   start=resumed_from) as report:  # fmt: skip
                _train(config, run_dir, continues, _Progress(report))
    except BaseException:
        checkpoint = run_dir / CHECKPOINT_NAME
        if resume is None and (not checkpoint.exists() or (fork is not None and checkpoint.stat().st_mtime_ns == copied)):
            # Nothing resumable was written (a fork's copied checkpoint is the source's): remove
            # the half-made folder, so that it is never taken for the experiment's newest run.
            shutil.rmtree(run_dir, ignore_errors=True)
        raise
    if resume is not None:  # only a resume that trained: a refused one leaves the folder as it was
        record_resume(run_dir, resumed_from, config.total_steps, argv=["ltlx", *sys.argv[1:]])
    print(run_dir)


def _fork(source: Path, results: Path, overrides: list[str], steps: int | None, device: str | None) -> tuple[ExperimentConfig, Path, int]:
    """The fork's config (the source's with the overrides, re-validated), its new run folder
    (removed again if anything about the fork fails) and the checkpoint step it starts from."""
    from ltlx.cli.compiling import check_device, check_run_config
    from ltlx.eval.results_csv import EvalCsvError, checkpoint_csvs, keep_evaluations_through, learning_curve_csvs
    from ltlx.train.checkpoint import CHECKPOINT_NAME
    from ltlx.train.run_lock import LOCK_NAME

    extra = _with_flags(overrides, seed=None, steps=steps, device=device)
    try:
        config = load_run_config(source, extra)
    except ConfigError as err:
        raise CliError(str(err)) from None
    check_device(config.device)
    check_run_config(config, load_registry().suites, str(source / CONFIG_NAME))
    if not (source / CHECKPOINT_NAME).exists():
        raise CliError(f"{source} has no checkpoint to fork from")
    # A source still training may write a newer checkpoint while it is copied: the checkpoint goes
    # first, so every other file is at least as new, and resuming cuts the logs back to it.
    try:
        path = fork_run_dir(source, results, config, first=(CHECKPOINT_NAME,), skip=(LOCK_NAME,), argv=["ltlx", *sys.argv[1:]])
    except OSError as err:
        raise CliError(f"cannot copy {source} into a fork: {err}") from None
    try:
        step = int(_loaded_checkpoint(path / CHECKPOINT_NAME)["loop"]["step"])
        if config.total_steps <= step:
            raise CliError(f"the fork would end at total_steps {config.total_steps}, not past the checkpoint's step {step}: pass --steps")
        # the source's learning curves up to the step are the fork's; `ltlx eval` files of a
        # later checkpoint evaluated weights the fork does not have
        for curve in learning_curve_csvs(path):
            try:
                keep_evaluations_through(curve, step, run=path.name)
            except EvalCsvError as err:
                raise CliError(str(err)) from None
        for evaluated, checkpoint_step in checkpoint_csvs(path).items():
            if checkpoint_step > step:
                evaluated.unlink()
        record_fork(path, source, step, extra)
    except BaseException:
        shutil.rmtree(path, ignore_errors=True)
        raise
    return config, path, step


def _loaded_checkpoint(path: Path) -> dict[str, Any]:
    """The checkpoint at `path`; a damaged one is a one-line error."""
    from ltlx.train.checkpoint import CheckpointError, load_checkpoint

    try:
        return load_checkpoint(path)
    except CheckpointError as err:
        raise CliError(str(err)) from None


def _check_resumable(run_dir: Path) -> None:
    """The run's checkpoint, if it has one, loads: a damaged one is reported before anything changes."""
    from ltlx.train.checkpoint import CHECKPOINT_NAME

    if (run_dir / CHECKPOINT_NAME).exists():
        _loaded_checkpoint(run_dir / CHECKPOINT_NAME)


def _train(config: ExperimentConfig, run_dir: Path, resume: bool, progress: Any) -> None:
    """The engine behind `ltlx train`, with its user-facing failures as one-line errors."""
    from ltlx.agents.build import LearnerMismatch
    from ltlx.eval.results_csv import EvalCsvError
    from ltlx.train.checkpoint import CheckpointError
    from ltlx.train.csv_logs import ResumeError
    from ltlx.train.explore import ConfigMismatch
    from ltlx.train.run_lock import RunLocked
    from ltlx.train.trainers import train

    try:
        train(config, run_dir, resume=resume, evaluator=suite_evaluator(config, run_dir), progress=progress)
    except (ConfigMismatch, LearnerMismatch, ResumeError, RunLocked, CheckpointError, EvalCsvError) as err:
        raise CliError(str(err)) from None
