"""A resolved sweep: its trials with what the registry says about each, the sweep folder's layout,
and the record SWEEP/sweep.json that makes rerunning the same command resume the same study.

Layout of a sweep folder (a single eval suite; with several, the comparison files go to SWEEP/SUITE/):

    sweep.json               the resolved grid and every trial (written before anything runs)
    status.csv               one row per job (`ltlx.sweep.status`)
    logs/TRIAL.log           each trial's `ltlx train` (and final `ltlx eval`) output, attempt by attempt
    trials/TRIAL/runs/...    the trial's run folder (`ltlx train --results SWEEP/trials/TRIAL`; `--runs`)
    curves/TRIAL.csv         copies of the learning curves; compare.csv, SUITE.png, table.md, timing.csv,
    final/TRIAL.csv          goals/, random.csv and oracle.csv: the comparison (`ltlx.sweep.compare`)
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlx.config.schema import METHOD_SECTIONS, ExperimentConfig
from ltlx.files import write_text_atomic
from ltlx.sweep.grid import SweepGrid, TrialSpec, expand

RECORD_NAME = "sweep.json"
RECORD_FORMAT = 1


class SweepMismatch(ValueError):
    """The sweep folder holds another study; the message is one line saying what differs."""


def thread_key(method: str, threads: int) -> str:
    """The override that sets a trial's torch threads, in the section that holds its method's
    learner: trials share the cores, and a second thread per process only adds contention."""
    section = "agent" if "agent" in METHOD_SECTIONS[method] else method
    return f"{section}.num_threads={threads}"


@dataclass(frozen=True, slots=True)
class TrialPlan:
    spec: TrialSpec
    method: str
    env: str
    suite: str | None
    """The experiment's eval suite: its learning curve is what the comparison reads."""
    target_steps: int
    train_overrides: tuple[str, ...]
    """`--set` items of the trial's first `ltlx train`: the thread setting, then the grid's."""

    @property
    def id(self) -> str:
        return self.spec.id


@dataclass(frozen=True, slots=True)
class SweepLayout:
    root: Path
    runs: Path
    """Holds one `--results` folder per trial (default ROOT/trials)."""

    @property
    def record(self) -> Path:
        return self.root / RECORD_NAME

    @property
    def status(self) -> Path:
        return self.root / "status.csv"

    @property
    def timing(self) -> Path:
        return self.root / "timing.csv"

    def trial_root(self, trial_id: str) -> Path:
        return self.runs / trial_id

    def archive_root(self, trial_id: str) -> Path:
        """A finished trial's small files (SWEEP/archive/TRIAL/runs/EXPERIMENT/RUN/), laid out like its
        results folder: what a committed sweep keeps of a trial whose checkpoints stayed behind."""
        return self.root / "archive" / trial_id

    def log(self, name: str) -> Path:
        return self.root / "logs" / f"{name}.log"

    def final_csv(self, trial_id: str) -> Path:
        return self.root / "final" / f"{trial_id}.csv"

    def goals_csv(self, trial_id: str) -> Path:
        return self.root / "goals" / f"{trial_id}.csv"


@dataclass(frozen=True, slots=True)
class SweepPlan:
    grid: SweepGrid
    trials: tuple[TrialPlan, ...]
    layout: SweepLayout

    @property
    def suites(self) -> tuple[str, ...]:
        return tuple(sorted({t.suite for t in self.trials if t.suite is not None}))

    def suite_dir(self, suite: str) -> Path:
        """Where a suite's comparison goes: the sweep folder, or SWEEP/SUITE/ when there are several."""
        return self.layout.root if len(self.suites) <= 1 else self.layout.root / suite


Resolver = Callable[[TrialSpec, Sequence[str]], ExperimentConfig]
"""resolve(trial, overrides) -> the validated config `ltlx train` would run, or an error naming the
trial (the CLI passes `ltlx train`'s own resolution, so a sweep refuses what train would refuse)."""


def build_plan(grid: SweepGrid, layout: SweepLayout, method_of: Callable[[str], str], resolve: Resolver, threads: int) -> SweepPlan:
    """Resolve every trial of `grid` before anything runs: a bad grid point fails the whole sweep
    up front instead of one trial at run time."""
    trials = []
    for spec in expand(grid):
        overrides = (thread_key(method_of(spec.experiment), threads), *spec.overrides)
        config = resolve(spec, overrides)
        trials.append(TrialPlan(spec, config.method, config.env.name, config.eval_suite, config.total_steps, overrides))
    return SweepPlan(grid, tuple(trials), layout)


def default_root(results: Path, grid: SweepGrid) -> Path:
    """RESULTS/sweeps/EXPERIMENTS__HASH: the same command (any --steps) maps to the same folder."""
    digest = hashlib.sha1(json.dumps(grid.identity(), sort_keys=True).encode()).hexdigest()[:8]
    return results / "sweeps" / f"{'+'.join(grid.experiments)[:80]}__{digest}"


def record(plan: SweepPlan, argv: Sequence[str]) -> dict[str, Any]:
    from ltlx.config.run_dir import package_versions

    return {
        "format": RECORD_FORMAT,
        "command": grid_command(plan.grid),
        "argv": list(argv),
        "written": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "ltlx": package_versions()["ltlx"],
        "grid": {**plan.grid.identity(), "steps": plan.grid.steps},
        "runs": runs_entry(plan.layout),
        "trials": [
            {"id": t.id, "experiment": t.spec.experiment, "seed": t.spec.seed, "point": dict(t.spec.point),
             "overrides": list(t.train_overrides), "method": t.method, "env": t.env, "suite": t.suite, "steps": t.target_steps}
            for t in plan.trials
        ],  # fmt: skip
    }


def grid_command(grid: SweepGrid) -> str:
    """The `ltlx sweep` command of a grid, as a user would type it (the record's way back to it)."""
    import shlex

    seeds = ",".join(str(s) for s in grid.seeds)
    parts = ["ltlx", "sweep", *grid.experiments, "--seeds", seeds]
    parts += ["--steps", str(grid.steps)] if grid.steps is not None else []
    parts += ["--preset", grid.preset] if grid.preset else []
    parts += ["--device", grid.device] if grid.device else []
    for axis in grid.axes:
        parts += ["--set", f"{axis.key}={','.join(axis.values)}"]
    return " ".join(shlex.quote(p) for p in parts)


def runs_entry(layout: SweepLayout) -> str:
    """The record's note of where the trials' run folders are: relative to the sweep folder when
    inside it (the default SWEEP/trials), so that a sweep folder moved or checked out elsewhere
    is still the same study; absolute otherwise."""
    runs, root = layout.runs.resolve(), layout.root.resolve()
    return str(runs.relative_to(root)) if runs.is_relative_to(root) else str(runs)


def write_record(plan: SweepPlan, argv: Sequence[str]) -> None:
    write_text_atomic(plan.layout.record, json.dumps(record(plan, argv), indent=2) + "\n")


def check_same_study(plan: SweepPlan) -> None:
    """A sweep folder that already has a record must hold this study: the same grid and run
    folders, with no trial's budget lowered. A larger budget is allowed: it extends the trials."""
    path = plan.layout.record
    if not path.exists():
        return
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
        old_grid, old_trials = old["grid"], {t["id"]: t for t in old["trials"]}
    except (OSError, ValueError, KeyError, TypeError):
        raise SweepMismatch(f"{path} is not a sweep record; use another --out or remove it") from None
    again = f"rerun its own command ({old.get('command', 'see its sweep.json')}) or use another --out"
    new_grid = plan.grid.identity()
    for key, value in new_grid.items():
        if old_grid.get(key) != value:
            raise SweepMismatch(
                f"{plan.layout.root} holds another sweep: its {key} is {_show(old_grid.get(key))}, not {_show(value)}; {again}"
            )
    if old.get("runs") not in (runs_entry(plan.layout), str(plan.layout.runs.resolve())):
        raise SweepMismatch(f"{plan.layout.root} keeps its run folders in {old.get('runs')}, not {plan.layout.runs}; {again}")
    for trial in plan.trials:
        before = old_trials.get(trial.id, {}).get("steps", 0)
        if trial.target_steps < before:
            raise SweepMismatch(
                f"trial {trial.id} already has a budget of {before:,} steps; --steps can grow a sweep, not shrink it ({again})"
            )


def _show(value: object) -> str:
    if isinstance(value, list):
        return ",".join(str(v) for v in value) or "none"
    if isinstance(value, dict):
        return " ".join(f"{k}={','.join(map(str, v))}" for k, v in value.items()) or "no --set"
    return "none" if value is None else str(value)

