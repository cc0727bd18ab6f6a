"""`ltlx sweep EXPERIMENT...`: a multi-seed, multi-method study on this machine or a Ray cluster.

The command validates the whole grid first (every trial resolved as `ltlx train` would), records
it in the sweep folder, runs the jobs (`ltlx.sweep`) with a progress view on stderr, then prints
the status table and the comparison on stdout; the last line is the sweep folder.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import os
import sys
from collections.abc import Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.console import Console

from ltlx.cli.errors import CliError
from ltlx.cli.output import console as output_console
from ltlx.cli.progress import Report, progress_reporter
from ltlx.cli.output import table
from ltlx.sweep.grid import GridError, SweepGrid, TrialSpec, parse_axes, parse_seeds
from ltlx.sweep.status import FAILED, FINISHED, INTERRUPTED, REFERENCE, RUNNING, SKIPPED, TRAIN, JobStatus

if TYPE_CHECKING:
    from rich.table import Table

    from ltlx.config.schema import ExperimentConfig, TaskSuite
    from ltlx.sweep.backends import Backend
    from ltlx.sweep.plan import Resolver, SweepPlan
    from ltlx.sweep.study import SweepOutcome


class BackendName(str, enum.Enum):
    local = "local"
    ray = "ray"


_STATE_STYLE = {FINISHED: "green", RUNNING: "cyan", FAILED: "red", SKIPPED: "yellow", INTERRUPTED: "yellow"}


def _steps_cell(s: JobStatus) -> str:
    if s.kind == TRAIN:
        return f"{s.steps_done:,}/{s.target_steps:,}"
    return "-" if s.kind == REFERENCE or not s.steps_done else f"@ {s.steps_done:,}"


def _wall_cell(seconds: float) -> str:
    if seconds <= 0 or math.isnan(seconds):
        return "-"
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


def status_table(statuses: Sequence[JobStatus], title: str, styled: bool = True) -> Table:
    columns = ("job", "state", "attempts", "steps", "wall", "last success", "error")
    t = table(title, columns, right=("attempts", "steps", "wall", "last success"))
    for s in statuses:
        state = f"[{_STATE_STYLE[s.state]}]{s.state}[/]" if styled and s.state in _STATE_STYLE else s.state
        success = "-" if math.isnan(s.last_success) else f"{s.last_success:.2f}"
        t.add_row(s.job, state, str(s.attempts), _steps_cell(s), _wall_cell(s.wall_s), success, s.error)
    return t


def _counts(statuses: Sequence[JobStatus]) -> dict[str, int]:
    return {state: sum(s.state == state for s in statuses) for state in (FINISHED, RUNNING, FAILED)}


class _LiveView:
    """On a terminal: one line per job (state, steps, wall time, success), redrawn in place, with
    the events printed above it."""

    def __init__(self, console: Console, root: Path) -> None:
        from rich.live import Live

        self.root = root
        self.live = Live(console=console, refresh_per_second=2, transient=True)

    def __enter__(self) -> _LiveView:
        self.live.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.live.__exit__(None, None, None)

    def event(self, status: JobStatus, message: str) -> None:
        self.live.console.print(f"sweep: {status.job} {message}", markup=False, highlight=False)

    def tick(self, statuses: Sequence[JobStatus]) -> None:
        c = _counts(statuses)
        title = f"sweep {self.root}: {c[FINISHED]}/{len(statuses)} finished, {c[RUNNING]} running, {c[FAILED]} failed"
        self.live.update(status_table(statuses, title))


class _PlainView:
    """In a log: a line per event, and every 10 s one progress line over all trials' env steps.

    The count is the steps done before this command plus the steps its trials have trained since,
    so a trial resumed from a checkpoint older than its last reported step (a kill lands between
    checkpoints) retrains those steps without ever counting backwards: the rate and ETA stay the
    sweep's real training speed.
    """

    def __init__(self, console: Console, statuses: Sequence[JobStatus]) -> None:
        self.console = console
        self._seen = {s.job: _train_steps(s) for s in statuses if s.kind == TRAIN}
        self._done = sum(self._seen.values())
        total = sum(s.target_steps for s in statuses if s.kind == TRAIN)
        self._total = total
        self._reporter = progress_reporter(total, "sweep", console=console, fields=("finished", "running", "failed"),
                                           start=self._done)  # fmt: skip
        self.report: Report | None = None

    def __enter__(self) -> _PlainView:
        self.report = self._reporter.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._reporter.__exit__(None, None, None)

    def event(self, status: JobStatus, message: str) -> None:
        self.console.file.write(f"sweep: {status.job} {message}\n")
        self.console.file.flush()

    def tick(self, statuses: Sequence[JobStatus]) -> None:
        for s in statuses:
            if s.kind == TRAIN:
                now = _train_steps(s)
                self._done += max(0, now - self._seen.get(s.job, now))
                self._seen[s.job] = now
        if self.report is not None:
            self.report(min(self._done, self._total), _counts(statuses))


def _train_steps(status: JobStatus) -> int:
    return min(status.steps_done, status.target_steps)


def _resolver(grid: SweepGrid) -> Resolver:
    """`ltlx train`'s own resolution of each trial (preset, --set, seed, steps, device, suites,
    env kwargs), once per experiment and grid point; other seeds only re-check the seed."""
    from ltlx.cli.train_cmd import resolve_config
    from ltlx.config.strict import ConfigError

    resolved: dict[tuple[str, tuple[str, ...]], ExperimentConfig] = {}

    def resolve(spec: TrialSpec, overrides: Sequence[str]) -> ExperimentConfig:
        key = (spec.experiment, tuple(overrides))
        try:
            if key not in resolved:
                resolved[key] = resolve_config(spec.experiment, preset=grid.preset, overrides=list(overrides), seed=spec.seed,
                                               steps=grid.steps, device=grid.device)  # fmt: skip
                return resolved[key]
            return dataclasses.replace(resolved[key], seed=spec.seed)
        except CliError as err:
            raise CliError(f"trial {spec.id}: {err.message}") from None
        except ConfigError as err:
            raise CliError(f"trial {spec.id}: {err}") from None

    return resolve


def _job_environment() -> dict[str, str]:
    """What a job process needs to see the sweep's registry: a ./experiments of the sweep's working
    directory, or $LTLX_EXPERIMENTS, by absolute path (a Ray worker runs elsewhere)."""
    from ltlx.config.registry import registry_roots

    roots = registry_roots()
    return {"LTLX_EXPERIMENTS": str(roots[-1].resolve())} if len(roots) > 1 else {}


def _make_backend(name: BackendName, address: str | None, jobs: int | None, threads: int) -> Backend:
    if name is BackendName.local:
        from ltlx.sweep.backends import LocalBackend

        return LocalBackend(jobs or max(1, (os.cpu_count() or 1) // threads))
    from ltlx.sweep.ray_backend import RayBackend, RayUnavailable

    try:
        return RayBackend(address=address, jobs=jobs, threads=threads)
    except RayUnavailable as err:
        raise CliError(str(err)) from None


def _report(outcome: SweepOutcome, root: Path, threshold: float) -> None:
    from ltlx.cli.eval_cmd import print_comparison
    from ltlx.sweep.runner import log_tail

    out = output_console()
    c = _counts(outcome.statuses)
    out.print(status_table(outcome.statuses, f"sweep {root}: {c[FINISHED]}/{len(outcome.statuses)} jobs finished, {c[FAILED]} failed",
                           styled=out.is_terminal))  # fmt: skip
    for comparison in outcome.comparisons:
        print_comparison(out, comparison.curves, comparison.suite, threshold, 0.95,
                         title=f"suite {comparison.suite}: learning curves at the largest budget every arm reached (95% intervals)")  # fmt: skip
        if comparison.final is not None:
            print_comparison(out, comparison.final, comparison.suite, threshold, 0.95,
                             title=f"suite {comparison.suite}: final evaluations (95% intervals)")  # fmt: skip
        written = ["compare.csv", *(["compare_final.csv"] if comparison.final is not None else []), comparison.table.name]
        written += [comparison.figure.name] if comparison.figure is not None else []
        written += ["significance.csv"] if (comparison.folder / "significance.csv").exists() else []
        print(f"wrote {', '.join(written)} in {comparison.folder}", file=sys.stderr)
    for status in outcome.failed:
        print(f"{status.job} failed after {status.attempts} attempt(s); the end of {status.log}:", file=sys.stderr)
        for line in log_tail(Path(status.log)):
            print(f"    {line}", file=sys.stderr)


def sweep_command(
    experiments: list[str] = typer.Argument(None, help="Experiments of the registry to compare (`ltlx experiments` lists them).", show_default=False),
    seeds: str = typer.Option("0", "--seeds", help="Seeds of every experiment: a range 0-4, a list 0,2,5, or both (0-2,7)."),
    steps: int | None = typer.Option(None, "--steps", min=1, help="Env steps of every trial (default: each experiment's total_steps). Rerunning with more extends the trials."),
    overrides: list[str] = typer.Option([], "--set", help="KEY=V1,V2,...: one trial per value (several --set: every combination); KEY=V sets V in every trial. Values are YAML; commas inside [] {} or quotes do not split."),
    preset: str | None = typer.Option(None, "--preset", help="A preset every experiment has (e.g. quick, symbolic), applied before --set."),
    device: str | None = typer.Option(None, "--device", help="torch device of every trial: cpu, cuda or cuda:N."),
    backend: BackendName = typer.Option(BackendName.local, "--backend", help="local: a process pool on this machine; ray: Ray tasks (pip install 'ltlx[ray]')."),
    jobs: int | None = typer.Option(None, "--jobs", "-j", min=1, help="Processes at a time (default: CPU cores / --threads; with ray: the cluster's CPUs / --threads)."),
    address: str | None = typer.Option(None, "--address", help="With --backend ray: a running cluster (HOST:PORT, ray://HOST:PORT or auto); omitted: a local Ray instance."),
    threads: int = typer.Option(1, "--threads", min=1, help="torch/BLAS threads per trial (and CPUs it asks of Ray)."),
    retries: int = typer.Option(1, "--retries", min=0, help="Restarts of a failed process (a trial resumes from its checkpoint) before the job is reported as failed."),
    final_episodes: int = typer.Option(0, "--final-episodes", min=0, help="Episodes per task of a final `ltlx eval` of each finished trial (0: none), compared in compare_final.csv and table.md."),
    reference_episodes: int = typer.Option(5, "--reference-episodes", min=0, help="Episodes per task of the random (and, where the env has one, oracle) reference levels (0: none)."),
    threshold: float = typer.Option(0.8, "--threshold", min=0.0, max=1.0, help="Success rate of the comparison's 'steps to reach' column."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Sweep folder (default RESULTS/sweeps/EXPERIMENTS__HASH of the grid: the same command resumes the same sweep)."),
    runs: Path | None = typer.Option(None, "--runs", help="Where the trials' run folders go, one results folder per trial (default SWEEP/trials)."),
    results: Path = typer.Option(Path("results"), "--results", envvar="LTLX_RESULTS", help="Results folder of the default sweep folder ($LTLX_RESULTS if set)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress view."),
) -> None:
    """Run experiments × seeds × `--set` grids, each trial one `ltlx train` run, and compare them.

    Examples:

    ```
    ltlx sweep zones zones-gcrl --seeds 0-4 --steps 500000 --set agent.batch_size=128,256
    ltlx sweep toy toy-protogoal --seeds 0-2 --steps 20000 --jobs 2 --final-episodes 5
    ltlx sweep zones --seeds 0-4 --backend ray                        # a local Ray instance
    ltlx sweep zones --seeds 0-4 --backend ray --address 10.0.0.5:6379  # a running Ray cluster
    ```

    Every trial runs `ltlx train` in its own process with one torch thread (`--threads`), into
    SWEEP/trials/TRIAL/, its output in SWEEP/logs/TRIAL.log. A trial whose process fails is resumed
    from its checkpoint up to `--retries` times, then reported as failed (exit code 1).

    **Resume**: run the same command again. Finished trials are skipped, started ones resume from
    their checkpoints, failed ones get new retries; a different grid into the same folder is
    refused, a larger `--steps` extends every trial.

    **Outputs** (SWEEP/): sweep.json (the resolved grid), status.csv (per job: state, attempts,
    steps done, wall time, last success, error), and over the finished trials curves/, compare.csv
    (`ltlx eval --compare`), SUITE.png (`ltlx plot`), random.csv and oracle.csv (reference
    levels), final/ and compare_final.csv (`--final-episodes`), table.md, timing.csv and goals/.
    Arms are labelled by method when each experiment has its own and no `--set` varies, else by
    experiment and grid point.
    """
    from ltlx.config.registry import load_registry
    from ltlx.config.strict import ConfigError
    from ltlx.sweep.plan import SweepLayout, build_plan, default_root

    if address is not None and backend is not BackendName.ray:
        raise CliError("--address names a Ray cluster; add --backend ray")
    try:
        grid = SweepGrid(tuple(experiments or ()), parse_seeds(seeds), parse_axes(list(overrides)), preset, steps, device)
    except GridError as err:
        raise CliError(str(err)) from None
    if not grid.experiments:
        raise CliError("name at least one EXPERIMENT (see `ltlx experiments`)")
    if backend is BackendName.ray:
        from ltlx.sweep.ray_backend import RayUnavailable, check_address, require_ray

        try:  # before the grid is resolved: a missing Ray or an unreachable cluster fails at once
            if address is not None:
                check_address(address)
            require_ray()
        except RayUnavailable as err:
            raise CliError(str(err)) from None
    try:
        registry = load_registry()
        for name in grid.experiments:
            registry.experiment(name)
    except ConfigError as err:
        raise CliError(str(err)) from None
    root = out or default_root(results, grid)
    layout = SweepLayout(root, runs if runs is not None else root / "trials")
    try:
        plan = build_plan(grid, layout, lambda name: registry.experiment(name).method, _resolver(grid), threads)
    except GridError as err:
        raise CliError(str(err)) from None
    suites = {name: registry.suite(name) for name in plan.suites}
    try:
        outcome = _run(plan, suites, backend, address, jobs, threads, retries, final_episodes, reference_episodes, threshold, quiet)
    except KeyboardInterrupt:
        # typer turns a KeyboardInterrupt into an exit code that the CLI boundary does not pass on
        print(f"error: interrupted; the same command resumes the sweep in {root}", file=sys.stderr)
        raise SystemExit(130) from None
    _report(outcome, root, threshold)
    print(root)
    if outcome.failed:
        raise SystemExit(1)  # the CLI boundary returns it as the exit code (a typer.Exit would be swallowed there)


def _run(plan: SweepPlan, suites: dict[str, TaskSuite], backend_name: BackendName, address: str | None, jobs: int | None, threads: int, retries: int,
         final_episodes: int, reference_episodes: int, threshold: float, quiet: bool) -> SweepOutcome:  # fmt: skip
    from ltlx.sweep.jobs import EvalSettings
    from ltlx.sweep.plan import SweepMismatch
    from ltlx.sweep.runner import RunSettings
    from ltlx.sweep.status import read_status
    from ltlx.sweep.study import open_sweep, run_sweep
    from ltlx.train.run_lock import RunLocked

    settings = RunSettings(retries=retries, threads=threads, env=_job_environment())
    evaluation = EvalSettings(final_episodes=final_episodes, reference_episodes=reference_episodes)
    stderr = output_console(stderr=True)
    with ExitStack() as stack:
        try:
            stack.enter_context(open_sweep(plan, ["ltlx", *sys.argv[1:]]))
        except (RunLocked, SweepMismatch) as err:
            raise CliError(str(err)) from None
        view: _LiveView | _PlainView | None = None
        if not quiet:
            if stderr.is_terminal:
                view = stack.enter_context(_LiveView(stderr, plan.layout.root))
            else:
                known = read_status(plan.layout.status)
                trains = [JobStatus(job=t.id, kind=TRAIN, target_steps=t.target_steps,
                                    steps_done=known[t.id].steps_done if t.id in known else 0) for t in plan.trials]  # fmt: skip
                view = stack.enter_context(_PlainView(stderr, trains))
        return run_sweep(plan, lambda: _make_backend(backend_name, address, jobs, threads), suites,
                         evaluation=evaluation, settings=settings, observer=view, threshold=threshold)  # fmt: skip
