"""Benchmark: ltlx against the paper's baselines, in one engine, at one shared budget.

    python3 benchmarks/baselines.py zones    --steps 300000 --seeds 0 1 --jobs 2 --final-episodes 2
    python3 benchmarks/baselines.py minigrid --steps 300000 --seeds 0 1 --jobs 2 --preset symbolic --final-episodes 5

* **zones**: `zones` (ltlx), `zones-protogoal`, `zones-gcrl`, `zones-ltl2action`, on the avoidance suite.
* **minigrid**: `minigrid` (ltlx) and `minigrid-protogoal`, on the minigrid-unlock suite.

Every (experiment, seed) is one `ltlx train EXPERIMENT --seed K --steps N` process (torch with one
thread), `--jobs` at a time. Its learning curve is the run's own RUN/eval/SUITE.csv: `eval_episodes`
(20) episodes at every `eval_every` env steps, the first 20 tasks of the suite, as in the paper's
Figure 3 (20 episodes per point). A run folder of the same experiment and seed that already exists
under RESULTS/runs/ is resumed instead of restarted, so a killed benchmark loses at most one
checkpoint chunk per run. Then, from those curves:

* OUT/curves/EXPERIMENT_seedK.csv: a copy of each run's curve (small; committed);
* OUT/compare.csv: `ltlx eval --compare` at the largest budget every method reached: success,
  violations, discounted return (intervals over episodes, or over seeds with several) and the env
  steps at which the mean success rate first reaches 0.8;
* OUT/SUITE.png: `ltlx plot` of the curves;
* OUT/goals/EXPERIMENT_seedK.csv: for ltlx and protogoal, the last snapshot of the run's goal
  statistics (goals.csv: counts, pursuits, recent success, plausibility per tracked goal);
* OUT/random.csv, OUT/oracle.csv: the uniform-random policy and, where the env has one (toy,
  ZoneEnv: `ltlx.eval.zones_oracle`), the scripted oracle on the same suite (5 episodes per task),
  reference levels in the table and the figure;
* OUT/timing.csv: per run, wall_s from its start to its last learning-curve write (runs share the
  cores `--jobs` at a time) and the loop's own clock from metrics.csv (train_s; the explorer's
  includes its evaluations, GCRL-LTL's and LTL2Action's do not) with the env steps/s it gives.

`--final-episodes K` adds a larger final evaluation of each trained run with `ltlx eval --episodes K`
(K episodes per task, all tasks), compared in OUT/compare_final.csv, and OUT/table.md: the final
rates and return beside the curves' env steps to a success rate of 0.8.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import pandas as pd

from ltlx.config.registry import load_registry
from ltlx.config.schema import METHOD_SECTIONS
from ltlx.config.run_dir import RUN_INFO_NAME, load_run_config, runs_root
from ltlx.eval.loaders import PolicyLoadError, scripted_policy

SUITES: dict[str, tuple[str, ...]] = {
    "zones": ("zones", "zones-protogoal", "zones-gcrl", "zones-ltl2action"),
    "minigrid": ("minigrid", "minigrid-protogoal"),
}

def thread_key(method: str) -> str:
    """One torch thread per process (`--jobs` processes share the cores), set in the section that
    holds the method's learner."""
    return "agent.num_threads=1" if "agent" in METHOD_SECTIONS[method] else f"{method}.num_threads=1"


@dataclass
class Job:
    experiment: str
    seed: int
    method: str
    suite: str
    run: Path | None = None
    process: subprocess.Popen[bytes] | None = None
    log: BinaryIO | None = None
    started: float = 0.0
    wall_s: float = 0.0


def existing_run(results: Path, experiment: str, seed: int) -> Path | None:
    """The newest run folder of `experiment` with this seed (the one to resume), if any."""
    base = runs_root(results) / experiment
    if not base.is_dir():
        return None
    runs = sorted(p for p in base.iterdir() if p.is_dir() and f"__seed{seed}__" in p.name and (p / "checkpoint.pt").exists())
    return runs[-1] if runs else None


def train_command(job: Job, steps: int, results: Path, extra: list[str]) -> list[str]:
    sets = ["--set", thread_key(job.method)]
    if job.run is not None:
        return ["ltlx", "train", "--resume", str(job.run), "--steps", str(steps), "-q"]
    return ["ltlx", "train", job.experiment, "--seed", str(job.seed), "--steps", str(steps), "--results", str(results), "-q", *sets, *extra]


def run_parallel(jobs: list[Job], build: Callable[[Job], list[str]], logs: Path, parallel: int, what: str) -> None:
    """Run `build(job)` for every job, `parallel` processes at a time; stop at the first failure."""
    pending, active = list(jobs), []
    logs.mkdir(parents=True, exist_ok=True)
    while pending or active:
        while pending and len(active) < parallel:
            job = pending.pop(0)
            cmd = build(job)
            job.log = log = open(logs / f"{job.experiment}_seed{job.seed}.log", "ab")  # noqa: SIM115 - closed when the process ends
            log.write(("$ " + " ".join(cmd) + "\n").encode())
            log.flush()
            env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
            job.process = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
            job.started = time.monotonic()
            active.append(job)
            print(f"{what}: started {job.experiment} seed {job.seed}", flush=True)
        time.sleep(5)
        for job in list(active):
            assert job.process is not None
            code = job.process.poll()
            if code is None:
                continue
            active.remove(job)
            assert job.log is not None
            job.log.close()
            job.wall_s = time.monotonic() - job.started
            if code != 0:
                sys.exit(f"{what}: {job.experiment} seed {job.seed} failed with exit code {code}; see {logs}")
            print(f"{what}: finished {job.experiment} seed {job.seed} in {job.wall_s / 60:.1f} min", flush=True)


def train_seconds(run: Path) -> tuple[int, float]:
    """(env steps, seconds of training) from a run's metrics.csv: the loops log elapsed training time."""
    metrics = pd.read_csv(run / "metrics.csv")
    last = metrics.iloc[-1]
    for column in ("time/elapsed_s", "time/train_s"):
        if column in metrics.columns:
            return int(last["step"]), float(last[column])
    return int(last["step"]), float("nan")


def wall_seconds(run: Path, curve: Path) -> float:
    """Wall clock from the run's start (run.json) to the last write of its learning curve, which
    training makes last (a no-op resume writes nothing; a run killed and resumed counts the gap)."""
    started = dt.datetime.strptime(json.loads((run / RUN_INFO_NAME).read_text())["started"], "%Y%m%dT%H%M%SZ").replace(tzinfo=dt.UTC)
    return curve.stat().st_mtime - started.timestamp()


def reference_methods(env: str) -> list[str]:
    """The untrained reference rows for a suite's env: random always, oracle where one is registered."""
    try:
        scripted_policy("oracle", env)
    except PolicyLoadError:
        return ["random"]
    return ["random", "oracle"]


def write_table(final_csv: Path, curves_csv: Path, out: Path) -> None:
    """The side-by-side Markdown table: the final evaluation's rates and return (95 % intervals) and
    the learning curves' env steps to a mean success rate of 0.8."""
    final, curves = pd.read_csv(final_csv), pd.read_csv(curves_csv).set_index("method")

    def cell(row: pd.Series, metric: str) -> str:
        return f"{row[metric]:.2f} [{row[metric + '_low']:.2f}, {row[metric + '_high']:.2f}]"

    lines = [
        "| method | runs | env steps | episodes | success rate | violation rate | discounted return | steps to success ≥ 0.8 |",
        "|---|---:|---:|---:|---|---|---|---:|",
    ]
    for _, row in final.iterrows():
        reached = curves["steps_to_threshold"].get(row["method"], float("nan"))
        steps = "—" if row["method"] in ("random", "oracle") else ("not reached" if pd.isna(reached) else f"{int(reached):,}")
        lines.append(
            f"| {row['method']} | {row['runs']} | {row['evaluated_at']} | {row['episodes']} | {cell(row, 'success_rate')} | "
            f"{cell(row, 'violation_rate')} | {cell(row, 'discounted_return')} | {steps} |"
        )
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text(), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("benchmark", choices=sorted(SUITES))
    parser.add_argument("--steps", type=int, default=300_000, help="env steps of training per run (the shared budget)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--jobs", type=int, default=2, help="training processes at a time (one torch thread each)")
    parser.add_argument("--eval-every", type=int, default=None, help="override every experiment's eval_every")
    parser.add_argument("--preset", default=None, help="a preset every experiment of the benchmark has (minigrid: symbolic)")
    parser.add_argument("--final-episodes", type=int, default=0, help="episodes per task of a final `ltlx eval` (0: none)")
    parser.add_argument("--results", type=Path, default=Path("results"), help="holds runs/ (run folders are not committed)")
    parser.add_argument("--out", type=Path, default=None, help="default: results/baselines/BENCHMARK")
    parser.add_argument("--only", nargs="+", default=None, help="a subset of the benchmark's experiments")
    args = parser.parse_args()

    registry = load_registry()
    experiments = args.only or list(SUITES[args.benchmark])
    unknown = [e for e in experiments if e not in SUITES[args.benchmark]]
    if unknown:
        parser.error(f"--only: {', '.join(unknown)} not in the {args.benchmark} benchmark ({', '.join(SUITES[args.benchmark])})")
    out = args.out or Path("results/baselines") / args.benchmark
    out.mkdir(parents=True, exist_ok=True)
    extra = [] if args.eval_every is None else ["--set", f"eval_every={args.eval_every}"]
    if args.preset is not None:
        extra += ["--preset", args.preset]

    jobs = []
    for seed in args.seeds:
        for name in experiments:
            config = registry.experiment(name)
            jobs.append(Job(name, seed, config.method, str(config.eval_suite)))
    suite = jobs[0].suite
    tick = time.monotonic()
    for job in jobs:
        job.run = existing_run(args.results, job.experiment, job.seed)
    run_parallel(jobs, lambda job: train_command(job, args.steps, args.results, extra), out / "logs", args.jobs, "train")
    print(f"all training done in {(time.monotonic() - tick) / 60:.1f} min", flush=True)
    for job in jobs:
        job.run = existing_run(args.results, job.experiment, job.seed)

    curves = out / "curves"
    curves.mkdir(exist_ok=True)
    timing_path = out / "timing.csv"
    timing = []
    for job in jobs:
        assert job.run is not None
        curve = job.run / "eval" / f"{suite}.csv"
        shutil.copyfile(curve, curves / f"{job.experiment}_seed{job.seed}.csv")
        if (job.run / "goals.csv").exists():  # the explorer's goal statistics (ltlx, protogoal): the last snapshot
            goals = pd.read_csv(job.run / "goals.csv")
            (out / "goals").mkdir(exist_ok=True)
            goals[goals["step"] == goals["step"].max()].to_csv(out / "goals" / f"{job.experiment}_seed{job.seed}.csv", index=False)
        steps, seconds = train_seconds(job.run)
        config = load_run_config(job.run)
        timing.append({
            "experiment": job.experiment, "method": config.method, "seed": job.seed, "run": job.run.name, "env_steps": steps,
            "wall_s": round(wall_seconds(job.run, curve), 1), "train_s": round(seconds, 1), "train_steps_per_s": round(steps / seconds, 1),
        })  # fmt: skip
    # rows of runs this invocation did not touch (other seeds run separately) are kept
    previous = pd.read_csv(timing_path) if timing_path.exists() else None
    merged = pd.DataFrame(timing)
    if previous is not None and "wall_s" in previous.columns:
        merged = pd.concat([previous[~previous["run"].isin(merged["run"])], merged], ignore_index=True)
    merged.sort_values(["seed", "experiment"]).to_csv(timing_path, index=False)
    # Reference levels without training (5 episodes per task): uniform random, and the scripted
    # oracle where the suite's env has one (toy, ZoneEnv), the floor and the ceiling of the table.
    references = []
    for method in reference_methods(registry.suite(suite).env):
        reference = out / f"{method}.csv"
        if not reference.exists():
            subprocess.run(["ltlx", "eval", "--tasks", suite, "--method", method, "--episodes", "5", "--out", str(reference)], check=True)
        references.append(str(reference))
    curve_files = [*sorted(str(p) for p in curves.glob("*.csv")), *references]
    subprocess.run(["ltlx", "eval", "--compare", *curve_files, "--out", str(out / "compare.csv")], check=True)
    subprocess.run(["ltlx", "plot", *curve_files, "--out", str(out / f"{suite}.png")], check=True)

    if args.final_episodes > 0:
        finals = out / "final"
        finals.mkdir(exist_ok=True)

        expected = args.final_episodes * len(registry.suite(suite).tasks)

        def target(job: Job) -> Path:
            return finals / f"{job.experiment}_seed{job.seed}.csv"

        def complete(job: Job) -> bool:
            """Already evaluated: the file holds this run's `expected` episodes at its final step."""
            if not target(job).exists():
                return False
            rows = pd.read_csv(target(job))
            assert job.run is not None
            return len(rows[(rows["run"] == job.run.name) & (rows["env_step"] == train_seconds(job.run)[0])]) >= expected

        def final_eval(job: Job) -> list[str]:
            assert job.run is not None
            target(job).unlink(missing_ok=True)  # a fresh file: `ltlx eval` appends
            return ["ltlx", "eval", "--tasks", suite, "--run", str(job.run), "--episodes", str(args.final_episodes), "--out", str(target(job))]

        todo = [job for job in jobs if not complete(job)]
        run_parallel(todo, final_eval, out / "logs", args.jobs, "final evaluation")
        final_files = [*sorted(str(p) for p in finals.glob("*.csv")), *references]
        # Each run's final policy, whatever its last step: LTL2Action's PPO ends on an update boundary
        # past the budget (16 × 4096 frames per update), the others on it.
        last = max(int(pd.read_csv(f)["env_step"].max()) for f in final_files)
        subprocess.run(["ltlx", "eval", "--compare", *final_files, "--at", str(last), "--out", str(out / "compare_final.csv")], check=True)
        write_table(out / "compare_final.csv", out / "compare.csv", out / "table.md")


if __name__ == "__main__":
    main()
