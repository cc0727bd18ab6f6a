"""Benchmark: ltlx against the paper's baselines, in one engine, at one shared budget.

    python3 benchmarks/baselines.py zones    --steps 300000 --seeds 0 1 --jobs 2 --final-episodes 2
    python3 benchmarks/baselines.py minigrid --steps 300000 --seeds 0 1 --jobs 2 --preset symbolic --final-episodes 5

* **zones**: `zones` (ltlx), `zones-protogoal`, `zones-gcrl`, `zones-ltl2action`, on the avoidance suite.
* **minigrid**: `minigrid` (ltlx) and `minigrid-protogoal`, on the minigrid-unlock suite.

A named `ltlx sweep` over those experiments; the command it runs is printed first, e.g.

    ltlx sweep zones zones-protogoal zones-gcrl zones-ltl2action --seeds 0,1 --steps 300000 --jobs 2
        --final-episodes 2 --out results/baselines/zones --runs results/runs/baselines/zones

Every (experiment, seed) is one `ltlx train` process with one torch thread, `--jobs` at a time;
its learning curve is the run's own RUN/eval/SUITE.csv (`eval_episodes` = 20 episodes at every
`eval_every` env steps, the suite's first 20 tasks, as in the paper's Figure 3). A killed benchmark
resumes with the same command (finished runs are skipped, started ones resume from their
checkpoints). The sweep writes into OUT (default results/baselines/BENCHMARK; see `ltlx sweep --help`):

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
* OUT/timing.csv: per run, wall_s (the wall time of its training processes; runs share the cores
  `--jobs` at a time) and the loop's own clock from metrics.csv (train_s; the explorer's includes
  its evaluations, GCRL-LTL's and LTL2Action's do not) with the env steps/s it gives;
* OUT/logs/EXPERIMENT_seedK.log, OUT/status.csv, OUT/sweep.json: the sweep's own records.

`--final-episodes K` adds a larger final evaluation of each trained run with `ltlx eval --episodes K`
(K episodes per task, all tasks) into OUT/final/, compared in OUT/compare_final.csv, and OUT/table.md:
the final rates and return beside the curves' env steps to a success rate of 0.8. Run folders go
to RESULTS/runs/baselines/BENCHMARK/ (not committed). Other seeds or `--only` make another study:
give it its own `--out`.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from ltlx.cli.app import main as ltlx_main

SUITES: dict[str, tuple[str, ...]] = {
    "zones": ("zones", "zones-protogoal", "zones-gcrl", "zones-ltl2action"),
    "minigrid": ("minigrid", "minigrid-protogoal"),
}


def sweep_argv(args: argparse.Namespace) -> list[str]:
    """The `ltlx sweep` arguments of a benchmark invocation."""
    experiments = args.only or list(SUITES[args.benchmark])
    out = args.out or Path("results/baselines") / args.benchmark
    argv = ["sweep", *experiments, "--seeds", ",".join(str(s) for s in args.seeds), "--steps", str(args.steps), "--jobs", str(args.jobs)]
    argv += ["--final-episodes", str(args.final_episodes), "--out", str(out), "--runs", str(args.results / "runs" / "baselines" / args.benchmark)]
    argv += ["--preset", args.preset] if args.preset is not None else []
    argv += ["--set", f"eval_every={args.eval_every}"] if args.eval_every is not None else []
    return argv


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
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
    args = parser.parse_args(argv)
    unknown = [e for e in args.only or () if e not in SUITES[args.benchmark]]
    if unknown:
        parser.error(f"--only: {', '.join(unknown)} not in the {args.benchmark} benchmark ({', '.join(SUITES[args.benchmark])})")
    return args


def main(argv: list[str] | None = None) -> int:
    command = sweep_argv(parse_args(argv))
    print("$ ltlx " + " ".join(shlex.quote(a) for a in command), flush=True)
    return ltlx_main(command)


if __name__ == "__main__":
    sys.exit(main())
