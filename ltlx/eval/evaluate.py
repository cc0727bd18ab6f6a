"""Evaluating a `TaskPolicy` on a task suite: episodes in parallel, scored by eval's own automata.

Protocol (`evaluate_suite`):

- **Episodes**: `episodes` episodes, numbered e = 0, 1, ...; episode e runs task e mod n_tasks of
  the suite (tasks taken in turn), repeat r = e // n_tasks of that task, on the layout
  `reset(seed=task.layout_seed + r)`. The first pass over the suite therefore uses exactly the
  suite's fixed layouts; further repeats get fresh layouts that are just as reproducible (repeats
  on the same layout would be identical for a deterministic policy and a deterministic env).
  Training evaluates `eval_episodes` (20) episodes, i.e. the first 20 tasks, at every point, so
  the points of a learning curve are comparable; `ltlx eval --episodes K` runs K per task.
- **Scoring** is independent of the policy: per sub-env, eval steps the task's automaton on the
  first state's label and then on `info["label"]` after every env step. Success: an accepting
  state is reached; violation: a rejecting state is reached; otherwise a failure when the env ends
  the episode (its time limit or termination) or after `max_steps` steps. R = +1 / −1 / 0 and
  discounted_return = R · γ^(T−1) with γ the suite's (`ltlx.eval.stats.discounted_return`).
- **Infinite-horizon tasks** (GF, FG, ... : `compile_formula(..., infinite=True)`) never end on
  acceptance: the episode runs to the env's end or `max_steps`, and eval counts its accepting
  visits with `ltlx.automaton.runs.AcceptingRuns` (the best run of the automaton; an LDBA's
  ε-jumps are taken in hindsight, so the score does not depend on the policy's own jumps). It
  ends early only at a rejecting sink (every run rejected: violation = rejecting_sink = 1).
  success = 1 when the episode reached its end with ≥ 1 accepting visit and no rejecting sink;
  the row's `accepting_visits` and `rejecting_sink` columns hold the infinite-horizon score.
- **Parallelism**: up to `num_envs` sub-envs of one vector env (ZoneEnv's batched vector env,
  or a `SyncVectorEnv` of `gym.make` for the others), autoreset NEXT_STEP; a sub-env whose episode
  ends is reset explicitly (`reset_mask`) with its next episode's layout seed. For policies whose
  actions per sub-env depend only on that sub-env, `num_envs` changes which episodes run side by
  side, not what they are, up to float rounding: a network's forward pass over a batch of 1 or 3
  rows can differ from the same rows in a batch of 16 in the last bits (torch picks its kernels by
  shape), and a closed-loop episode can grow that into another trajectory. The same seed and the
  same `num_envs` give identical rows; compare evaluations made with the same `num_envs`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from ltlx.automaton.runs import AcceptingRuns
from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.envs.catalog import env_info
from ltlx.envs.vector import make_vector_env
from ltlx.eval.protocol import EpisodeObserver, SeedablePolicy, TaskPolicy
from ltlx.eval.results_csv import EpisodeRow
from ltlx.eval.stats import discounted_return
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.compile import CompiledFormula, compile_formula
from ltlx.taskgraph.goals import GoalSpace

__all__ = [
    "EpisodeSpec",
    "SuiteCompileError",
    "compile_suite",
    "episode_specs",
    "evaluate_suite",
]


class SuiteCompileError(ValueError):
    """A suite task's formula does not compile for the suite's env (one line, names the task)."""


@dataclass(frozen=True, slots=True)
class EpisodeSpec:
    episode: int
    task: SuiteTask
    layout_seed: int


def episode_specs(suite: TaskSuite, episodes: int) -> list[EpisodeSpec]:
    """Episode e: task e mod n of the suite, on layout seed task.layout_seed + e // n."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    n = len(suite.tasks)
    return [EpisodeSpec(e, suite.tasks[e % n], suite.tasks[e % n].layout_seed + e // n) for e in range(episodes)]


def compile_suite(
    suite: TaskSuite, goal_space: GoalSpace = GoalSpace.FULL, tasks: Any = None, *, exclusive: bool = False
) -> dict[str, CompiledFormula]:
    """Compile the suite's formulas (or those of `tasks`) for its env, checking propositions.
    Infinite-horizon formulas are accepted (`compile_formula(..., infinite=True)`); with
    `exclusive`, task graphs read goals under the env's exclusive propositions (`EnvInfo.exclusive`)."""
    info = env_info(suite.env)
    compiled: dict[str, CompiledFormula] = {}
    for task in suite.tasks if tasks is None else tasks:
        if task.name in compiled:
            continue
        try:
            compiled[task.name] = compile_formula(
                task.formula, goal_space, propositions=info.propositions, aliases=dict(info.aliases), infinite=True,
                exclusive=info.exclusive if exclusive else (),
            )
        except ValueError as err:
            raise SuiteCompileError(f"suite {suite.name!r}, task {task.name!r}: {err}") from None
    return compiled


@dataclass(slots=True)
class _Episode:
    spec: EpisodeSpec
    compiled: CompiledFormula
    state: int
    steps: int = 0
    runs: AcceptingRuns | None = None
    """Infinite-horizon tasks: the accepting-visit score."""


def evaluate_suite(
    policy: TaskPolicy,
    suite: TaskSuite,
    *,
    episodes: int,
    seed: int,
    num_envs: int = 8,
    max_steps: int | None = None,
    goal_space: GoalSpace = GoalSpace.FULL,
    exclusive: bool = False,
    env_kwargs: Mapping[str, Any] | None = None,
    env: gym.vector.VectorEnv | None = None,
    on_row: Callable[[EpisodeRow], None] | None = None,
    observer: EpisodeObserver | None = None,
) -> list[EpisodeRow]:
    """Run `episodes` episodes of `suite` with `policy` and score them (protocol: module docstring).

    Args:
        policy: the method under evaluation; its `run`, `method`, `seed`, `env_step` fill the rows.
        suite: the task suite (its env, gamma and tasks).
        episodes: total episodes; tasks are taken in turn (`episode_specs`).
        seed: passed to `policy.seed_eval` if the policy is a `SeedablePolicy`; layouts come from
            the suite alone, so a deterministic policy gives the same rows for every seed.
        num_envs: sub-envs stepped together (at most `episodes` are built).
        max_steps: optional step cap per episode below the env's own time limit.
        goal_space: the goal space the policy plans in (the run's `task_graph.goal_space`).
        exclusive: plan on task graphs read under the env's exclusive propositions (the run's
            `task_graph.exclusive`); the automaton that scores an episode is the same either way.
        env_kwargs: `gymnasium.make` kwargs of the env (the run's `env.kwargs`, e.g. observation).
        env: a vector env of the suite's env to reuse (NEXT_STEP autoreset); it is not closed.
            Without it, one is built with `make_vector_env` and closed at the end.
        on_row: called with every row as soon as its episode ends (e.g. `EvalCsvWriter.append`).
        observer: told when each episode begins, after every step and when each episode is
            scored (`EpisodeObserver`), e.g. `ltlx.eval.episode_pictures.ZonePathPictures`.

    Returns the rows ordered by episode.
    """
    if max_steps is not None and max_steps < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps}")
    specs = episode_specs(suite, episodes)
    compiled = compile_suite(suite, goal_space, [s.task for s in specs], exclusive=exclusive)
    propositions = env_info(suite.env).propositions
    codec = LabelCodec(propositions)
    if isinstance(policy, SeedablePolicy):
        policy.seed_eval(seed)
    vec = env if env is not None else make_vector_env(suite.env, min(num_envs, len(specs)), env_kwargs)
    n = vec.num_envs
    queue = deque(specs)
    slots: list[_Episode | None] = [None] * n
    rows: list[EpisodeRow] = []

    def finish(i: int, success: bool, violation: bool) -> None:
        ep = slots[i]
        assert ep is not None
        runs = ep.runs
        if runs is not None:  # infinite horizon: success means "still accepting at the end"
            success = not violation and runs.visits > 0
        row = EpisodeRow(
            run=policy.run,
            method=policy.method,
            seed=int(policy.seed),
            env_step=int(policy.env_step),
            suite=suite.name,
            task=ep.spec.task.name,
            layout_seed=ep.spec.layout_seed,
            episode=ep.spec.episode,
            success=success,
            violation=violation,
            steps=ep.steps,
            discounted_return=discounted_return(success, violation, ep.steps, suite.gamma),
            accepting_visits=None if runs is None else runs.visits,
            rejecting_sink=None if runs is None else violation,
        )
        rows.append(row)
        slots[i] = None
        if observer is not None:
            observer.ended(i, row)
        if on_row is not None:
            on_row(row)

    def start(mask: np.ndarray, obs: np.ndarray | None, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reset the sub-envs in `mask` into their next episodes (or leave them idle)."""
        mask = mask.copy()
        while True:
            for i in np.flatnonzero(mask):
                if not queue:
                    mask[i] = False  # no episode left: the sub-env idles, its actions are ignored
                    continue
                spec = queue.popleft()
                c = compiled[spec.task.name]
                slots[i] = _Episode(spec, c, c.automaton.initial, runs=AcceptingRuns(c.automaton) if c.automaton.infinite else None)
            if not mask.any():
                break
            seeds = [slots[i].spec.layout_seed if mask[i] else None for i in range(n)]  # type: ignore[union-attr]
            new_obs, info = vec.reset(seed=seeds, options={"reset_mask": mask})
            obs = np.asarray(new_obs)
            fresh = codec.matrix(info["label"], n, present=info.get("_label"))
            labels = np.where(mask[:, None], fresh, labels)
            again = np.zeros(n, dtype=bool)
            for i in np.flatnonzero(mask):
                ep = slots[i]
                assert ep is not None
                if observer is not None:
                    observer.began(int(i), ep.spec.episode, ep.compiled.formula, vec)
                if ep.runs is not None:
                    ep.runs.start(codec.names(labels[i]))
                    if ep.runs.dead:
                        finish(i, False, True)
                        again[i] = True
                    else:
                        policy.reset(int(i), ep.compiled, obs[i], labels[i].copy())
                    continue
                ep.state = ep.compiled.automaton.step(ep.state, codec.names(labels[i]))
                if ep.state in ep.compiled.automaton.accepting:
                    finish(i, True, False)  # decided by the first state: T = 0
                    again[i] = True
                elif ep.state in ep.compiled.automaton.rejecting:
                    finish(i, False, True)
                    again[i] = True
                else:
                    policy.reset(int(i), ep.compiled, obs[i], labels[i].copy())
            mask = again
        assert obs is not None
        return obs, labels

    try:
        obs, labels = start(np.ones(n, dtype=bool), None, np.zeros((n, len(propositions)), dtype=bool))
        while any(s is not None for s in slots):
            actions = policy.act(obs, labels.copy())
            new_obs, _, terminated, truncated, info = vec.step(actions)
            if observer is not None:
                observer.stepped(vec)
            obs = np.asarray(new_obs)
            labels = codec.matrix(info["label"], n, present=info.get("_label"))
            ended = np.zeros(n, dtype=bool)
            for i, ep in enumerate(slots):
                if ep is None:
                    continue
                ep.steps += 1
                horizon = terminated[i] or truncated[i] or (max_steps is not None and ep.steps >= max_steps)
                if ep.runs is not None:
                    ep.runs.step(codec.names(labels[i]))
                    if not (ep.runs.dead or horizon):
                        continue
                    finish(i, False, ep.runs.dead)
                    ended[i] = True
                    continue
                ep.state = ep.compiled.automaton.step(ep.state, codec.names(labels[i]))
                if ep.state in ep.compiled.automaton.accepting:
                    finish(i, True, False)
                elif ep.state in ep.compiled.automaton.rejecting:
                    finish(i, False, True)
                elif horizon:
                    finish(i, False, False)
                else:
                    continue
                ended[i] = True
            if ended.any():
                obs, labels = start(ended, obs, labels)
    finally:
        if env is None:
            vec.close()
    return sorted(rows, key=lambda r: r.episode)
