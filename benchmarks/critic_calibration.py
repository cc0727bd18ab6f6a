"""Are a trained run's goal values right? V(s, g) along its own evaluation episodes against what followed.

    python3 benchmarks/critic_calibration.py --run RUN --suite blocked --episodes 1 --out calibration.csv
    python3 benchmarks/critic_calibration.py --summarise calibration.csv [...] [--out table.md]

The explorer plans on V(s, g), the low-level learner's value of an edge goal g (§3.2: edge
weights −log v), and the learner's actor climbs the same critic. This runs `ltlx eval`'s protocol
(`evaluate_suite`, the suite's layouts) with the trained policy wrapped: at every step it reads the
goal the policy pursues (`current_goal(i)`) and the learner's V(s, g) there (`Learner.value`), and
follows each goal until it ends. A goal *segment* ends with R(g) = +1 (every reach literal holds),
−1 (a maintain literal broke), or 0 (the policy moved on to another goal, or the episode ended).
The realised value of a step k steps before its segment's end is outcome · γ^k, the return R
pays the learner (γ of the run's learner), so on average V should equal it where the data is the
policy's own.

The CSV has one row per (steps to go band, outcome): the steps, the mean V and the mean realised
value; the summary prints them as Markdown, per run and suite. Read it as: where V is below the
realised value the planner overweights an edge (its −log v is too large); where V of segments that
end in a violation is near 0 instead of near −γ^k, the critic sees the failure coming as a lost
success, not as a broken constraint.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ltlx.config.registry import load_registry
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.loaders import PolicyLoadError, load_run_policy
from ltlx.files import atomic_path, read_csv_rows, write_csv_atomic
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import Goal, GoalLayout

COLUMNS = ("run", "suite", "steps_to_go", "outcome", "steps", "mean_value", "mean_realised")
BANDS = ((1, 20), (20, 50), (50, 100), (100, 200), (200, None))
"""Steps before the segment's end, [low, high): one CSV row per band and outcome."""
OUTCOMES = {1: "reached", -1: "violated", 0: "moved on / ended"}


def band_of(steps_to_go: int) -> str:
    for low, high in BANDS:
        if steps_to_go >= low and (high is None or steps_to_go < high):
            return f"{low}–{high}" if high is not None else f"≥ {low}"
    raise ValueError(f"steps to go must be >= 1, got {steps_to_go}")


@dataclass
class _Segment:
    goal: Goal
    values: list[float] = field(default_factory=list)


class _Labelled:
    """The evaluation's vector env, reporting the label matrix of every step to `on_step`."""

    def __init__(self, env: Any, propositions: tuple[str, ...], on_step: Any) -> None:
        self._env, self._on_step = env, on_step
        self._codec = LabelCodec(propositions)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._env, name)

    def step(self, actions: np.ndarray) -> Any:
        out = self._env.step(actions)
        info = out[4]
        self._on_step(self._codec.matrix(info["label"], self._env.num_envs, present=info.get("_label")))
        return out


@dataclass
class ValueRecorder:
    """A TaskPolicy that forwards to a trained ltlx policy and records (V, steps to go, outcome)
    for every step of every goal segment (module docstring)."""

    policy: Any
    layout: GoalLayout
    gamma: float
    propositions: tuple[str, ...]
    samples: list[tuple[float, int, int]] = field(default_factory=list)
    """(V at the step, steps to the segment's end, the segment's outcome)."""
    _open: dict[int, _Segment] = field(default_factory=dict)
    _running: set[int] = field(default_factory=set)
    """Sub-envs in an episode; the others are idle until their next one (or for good) and their
    rows of `act` are not read."""

    def __post_init__(self) -> None:
        self.method, self.run, self.seed, self.env_step = self.policy.method, self.policy.run, self.policy.seed, self.policy.env_step
        if not callable(getattr(self.policy, "current_goal", None)) or getattr(self.policy, "agent", None) is None:
            raise PolicyLoadError(f"method {self.policy.method!r} has no goal values to read (a trained ltlx run)")

    def seed_eval(self, seed: int) -> None:
        if hasattr(self.policy, "seed_eval"):
            self.policy.seed_eval(seed)

    def reset(self, i: int, compiled: Any, obs_i: np.ndarray, label_i: Any) -> None:
        self._close(i, 0)
        self.policy.reset(i, compiled, obs_i, label_i)
        self._running.add(i)

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = self.policy.act(obs, labels)
        rows, goals = [], []
        for i in sorted(self._running):
            goal = self.policy.current_goal(i)
            segment = self._open.get(i)
            if segment is not None and segment.goal != goal:
                self._close(i, 0)  # replanned, timed out, or the edge's goal changed
            if goal is None:
                continue
            if i not in self._open:
                self._open[i] = _Segment(goal)
            rows.append(i)
            goals.append(goal)
        if rows:
            values = self.policy.agent.value(np.asarray(obs)[rows], self.layout.encode_many(goals))
            for i, v in zip(rows, values, strict=True):
                self._open[i].values.append(float(v))
        return actions

    def stepped(self, labels: np.ndarray) -> None:
        """The env has stepped: a goal whose R is non-zero on its sub-env's new label has ended."""
        for i in list(self._open):
            names = [p for p, v in zip(self.propositions, labels[i], strict=True) if v]
            outcome = self._open[i].goal.reward(names)
            if outcome:
                self._close(i, int(outcome))

    def episode_ended(self, i: int) -> None:
        self._close(i, 0)
        self._running.discard(i)

    def _close(self, i: int, outcome: int) -> None:
        segment = self._open.pop(i, None)
        if segment is None:
            return
        n = len(segment.values)
        self.samples += [(v, n - k, outcome) for k, v in enumerate(segment.values)]


class _EndOfEpisode:
    """The EpisodeObserver that closes a sub-env's open segment when its episode is scored."""

    def __init__(self, recorder: ValueRecorder) -> None:
        self.recorder = recorder

    def began(self, i: int, episode: int, formula: str, env: Any) -> None:
        pass

    def stepped(self, env: Any) -> None:
        pass

    def ended(self, i: int, row: Any) -> None:
        self.recorder.episode_ended(i)


def learner_gamma(policy: Any) -> float:
    """γ of the policy's low-level learner (the discount of the values it reports), from its spec."""
    return float(policy.agent.spec()["config"]["gamma"])


def table_rows(samples: list[tuple[float, int, int]], gamma: float, run: str, suite: str) -> list[dict[str, Any]]:
    """The CSV rows: per band of steps to go and outcome, the steps, mean V and mean outcome · γ^k."""
    groups: dict[tuple[str, int], list[tuple[float, float]]] = {}
    for value, to_go, outcome in samples:
        groups.setdefault((band_of(to_go), outcome), []).append((value, outcome * gamma**to_go))
    rows = []
    for low, high in BANDS:
        band = band_of(low)
        for outcome in OUTCOMES:
            pairs = groups.get((band, outcome))
            if pairs:
                values, realised = np.asarray(pairs).T
                rows.append({"run": run, "suite": suite, "steps_to_go": band, "outcome": OUTCOMES[outcome], "steps": len(pairs),
                             "mean_value": round(float(values.mean()), 4), "mean_realised": round(float(realised.mean()), 4)})  # fmt: skip
    return rows


def record(run: Path, suite_name: str, *, episodes: int, num_envs: int) -> list[dict[str, Any]]:
    """Evaluate `run` on `episodes` episodes per task of the suite and return the CSV rows."""
    policy, config = load_run_policy(run)
    suite = load_registry().suite(suite_name)
    env = make_vector_env(suite.env, min(num_envs, episodes * len(suite.tasks)), dict(config.env.kwargs))
    propositions = ENVS[suite.env].propositions
    layout = GoalLayout(propositions, config.task_graph.goal_space)
    gamma = learner_gamma(policy)
    recorder = ValueRecorder(policy, layout, gamma, propositions)
    try:
        evaluate_suite(recorder, suite, episodes=episodes * len(suite.tasks), seed=config.seed, num_envs=num_envs,
                       goal_space=config.task_graph.goal_space, exclusive=config.task_graph.exclusive, env_kwargs=dict(config.env.kwargs),
                       env=_Labelled(env, propositions, recorder.stepped), observer=_EndOfEpisode(recorder))  # fmt: skip
    finally:
        env.close()
    return table_rows(recorder.samples, gamma, run.name, suite.name)


def summary(rows: list[dict[str, Any]]) -> str:
    lines = ["| run | suite | steps to go | segments ended | steps | mean V | mean realised value |", "|---|---|---|---|---:|---:|---:|"]
    lines += [
        f"| {r['run']} | {r['suite']} | {r['steps_to_go']} | {r['outcome']} | {r['steps']} | {float(r['mean_value']):.3f} | {float(r['mean_realised']):.3f} |"
        for r in rows
    ]
    return "\n".join(lines)


def read_rows(paths: list[Path]) -> list[dict[str, Any]]:
    return [row for path in paths for row in read_csv_rows(path, COLUMNS, "critic_calibration")]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path, help="a trained ltlx run folder")
    who.add_argument("--summarise", type=Path, nargs="+", metavar="CSV", help="tabulate CSVs written before")
    parser.add_argument("--suite", help="the suite to evaluate on (with --run)")
    parser.add_argument("--episodes", type=int, default=1, help="episodes per task (as ltlx eval --episodes)")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--out", type=Path, help="the CSV (with --summarise: the Markdown table)")
    args = parser.parse_args(argv)
    try:
        if args.summarise:
            table = summary(read_rows(args.summarise))
            print(table)
            if args.out is not None:
                with atomic_path(args.out) as tmp:
                    Path(tmp).write_text(table + "\n")
            return 0
        if args.suite is None or args.out is None:
            parser.error("--run needs --suite and --out")
        rows = record(args.run, args.suite, episodes=args.episodes, num_envs=args.num_envs)
    except (PolicyLoadError, ValueError, KeyError) as err:
        print(f"error: {str(err).splitlines()[0]}", file=sys.stderr)
        return 2
    write_csv_atomic(args.out, COLUMNS, rows)
    print(summary(rows))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
