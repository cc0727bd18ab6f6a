"""Where long tasks stall: every edge a trained policy pursues, how long it took and how it ended.

Runs `ltlx eval`'s protocol (`ltlx.eval.evaluate.evaluate_suite`) with the run's task policy
wrapped in `EdgeTrace`, which watches the policy's pursuit after every step and writes one row per
edge attempt: the task, the planned edge and its goal, the steps spent on it, and what ended it —
`edge_done` (the automaton moved along the plan), `off_plan`, `timeout` (the edge's step budget ran
out and the pursuit replanned without it), `accepted` / `violated` / `no_plan` (the task ended), or
`episode_end` (the env's time limit struck while the edge was being pursued). A summary per suite
follows: success, the mean steps of edges that were done, the share of failed episodes that ended
on each cause, and timeouts per episode.

    python3 benchmarks/edge_trace.py RUN --suite chain --episodes 48 --out results/edge_trace/chain.csv
    python3 benchmarks/edge_trace.py RUN --suite chain --set eval_retries=null --out ...   # a test-time rule, same weights
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ltlx.config.registry import load_registry
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.loaders import load_run_policy
from ltlx.explorer.policy import EVALUATION_RULES, apply_evaluation_rules, evaluation_rules
from ltlx.explorer.pursuit import Event
from ltlx.files import write_csv_atomic

COLUMNS = ("suite", "task", "episode", "attempt", "edge", "goal", "steps", "ended_by")
"""`task` is the formula; `episode` numbers the traced episodes in the order they started."""


@dataclass
class _Attempt:
    task: str
    episode: int
    attempt: int
    edge: str
    goal: str
    steps: int = 0


class EdgeTrace:
    """A TaskPolicy that forwards to `policy` and records its edge attempts (see the module docstring)."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy
        self.method, self.run, self.seed, self.env_step = policy.method, policy.run, policy.seed, policy.env_step
        self.formulas: dict[int, str] = {}
        self.rows: list[dict[str, Any]] = []
        self.open: dict[int, _Attempt] = {}
        self.episodes: dict[int, int] = {}
        self.started = 0

    def _close(self, i: int, ended_by: str) -> None:
        attempt = self.open.pop(i, None)
        if attempt is not None:
            self.rows.append({"suite": "", "task": attempt.task, "episode": attempt.episode, "attempt": attempt.attempt,
                              "edge": attempt.edge, "goal": attempt.goal, "steps": attempt.steps, "ended_by": ended_by})  # fmt: skip

    def _open(self, i: int, attempt: int) -> None:
        step = self.policy.last[i]
        if step.done:  # e.g. no plan at the start: every path needs an edge the policy prunes
            self.rows.append({"suite": "", "task": self.formulas[i], "episode": self.episodes[i], "attempt": attempt,
                              "edge": "-", "goal": "-", "steps": 0, "ended_by": step.event.value})  # fmt: skip
            return
        edge = "-" if step.edge is None else f"{step.edge[0]}->{step.edge[1]}"
        self.open[i] = _Attempt(self.formulas[i], self.episodes[i], attempt, edge, str(step.goal))

    def reset(self, i: int, compiled: Any, obs_i: np.ndarray, label_i: Any) -> None:
        self._close(i, "episode_end")
        self.policy.reset(i, compiled, obs_i, label_i)
        self.formulas[i] = compiled.formula
        self.episodes[i] = self.started
        self.started += 1
        self._open(i, 0)

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = self.policy.act(obs, labels)
        for i in list(self.open):
            attempt = self.open[i]
            attempt.steps += 1
            step = self.policy.last[i]
            if step.done:
                self._close(i, step.event.value)
            elif step.event not in (Event.CONTINUE, Event.STARTED):
                self._close(i, step.event.value)
                self._open(i, attempt.attempt + 1)
        return actions

    def finish(self) -> None:
        for i in list(self.open):
            self._close(i, "episode_end")


def trace(run: Path, suite_name: str, episodes: int, num_envs: int, rules: dict[str, Any]) -> tuple[list[dict[str, Any]], list[Any]]:
    policy, config = load_run_policy(run)
    apply_evaluation_rules(policy.explorer, rules)
    suite = load_registry().suite(suite_name)
    traced = EdgeTrace(policy)
    rows = evaluate_suite(traced, suite, episodes=episodes, seed=config.seed, num_envs=num_envs,
                          goal_space=config.task_graph.goal_space, exclusive=config.task_graph.exclusive,
                          env_kwargs=config.env.kwargs)  # fmt: skip
    traced.finish()
    for row in traced.rows:
        row["suite"] = suite_name
    return traced.rows, rows


def summary(suite: str, attempts: list[dict[str, Any]], episodes: list[Any]) -> str:
    # Traced episodes are numbered in the order they started, which is eval's episode order, less
    # the episodes decided by their first state (no policy ever ran them: steps 0).
    ran = sorted((e for e in episodes if e.steps > 0), key=lambda e: e.episode)
    last: dict[int, str] = {}
    for a in attempts:
        last[a["episode"]] = a["ended_by"]
    if len(ran) != len(last):
        raise RuntimeError(f"{suite}: traced {len(last)} episodes, eval ran {len(ran)}")
    failed = [k for k, e in enumerate(ran) if not e.success and not e.violation]
    done = [a["steps"] for a in attempts if a["ended_by"] == "edge_done"]
    timeouts = Counter(a["episode"] for a in attempts if a["ended_by"] == "timeout")
    stalled = [a["steps"] for a in attempts if a["episode"] in set(failed) and a["ended_by"] == "episode_end"]
    success = np.mean([e.success for e in episodes])
    lines = [
        f"{suite}: success {success:.2f}, violations {np.mean([e.violation for e in episodes]):.2f} over {len(episodes)} episodes; "
        f"{len(failed)} failed without a violation",
        f"  edges done: {len(done)}, mean {np.mean(done) if done else float('nan'):.0f} steps (median {np.median(done) if done else float('nan'):.0f})",
        "  failed episodes end on: " + (", ".join(f"{k} {v}" for k, v in Counter(last[k] for k in failed).most_common()) or "-"),
        f"  steps already spent on the edge the time limit struck: mean {np.mean(stalled) if stalled else float('nan'):.0f}",
        f"  edge timeouts per episode: mean {np.mean([timeouts.get(k, 0) for k in range(len(ran))]):.2f}; "
        f"in failed episodes {np.mean([timeouts.get(k, 0) for k in failed]) if failed else float('nan'):.2f}",
    ]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--suite", action="append", required=True, help="suite(s) to trace (repeatable)")
    parser.add_argument("--episodes", type=int, default=48,
                        help="episodes per suite in all: episode k runs task k mod (number of tasks); ltlx eval's --episodes is per task")
    parser.add_argument("--num-envs", type=int, default=8)
    parser.add_argument("--out", type=Path, required=True, help="CSV of edge attempts (one file for all suites)")
    parser.add_argument("--summary", type=Path, default=None, help="also write the printed summary to this file")
    parser.add_argument("--set", action="append", default=[], metavar="RULE=VALUE",
                        help=f"override one of the run's evaluation rules ({', '.join(EVALUATION_RULES)}), e.g. eval_retries=null")
    args = parser.parse_args(argv)
    rules: dict[str, Any] = {}
    for item in args.set:
        key, _, text = item.partition("=")
        rules[key] = yaml.safe_load(text)
    try:
        rules = evaluation_rules(rules)
    except ValueError as err:
        parser.error(f"--set: {err}")
    all_rows: list[dict[str, Any]] = []
    texts: list[str] = []
    for suite in args.suite:
        attempts, episodes = trace(args.run, suite, args.episodes, args.num_envs, rules)
        all_rows += attempts
        texts.append(summary(suite, attempts, episodes))
        print(texts[-1], flush=True)
    if args.summary is not None:
        args.summary.parent.mkdir(parents=True, exist_ok=True)
        args.summary.write_text("\n".join(texts) + "\n")
    write_csv_atomic(args.out, COLUMNS, all_rows)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
