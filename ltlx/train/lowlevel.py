"""The goal-conditioned low-level learner trained on its own (§2, §3.1): goals from a sampler.

`train_lowlevel` runs the `GoalPractice` method on the run engine (`ltlx.train.engine`): every
vector step acts for each sub-env's goal, appends the transition to that sub-env's open goal
segment, and ends the segment (storing it in the replay buffer, where hindsight relabelling happens
at sample time) when R ≠ 0 (success or violation), when the env terminates or truncates, or after
`goal_timeout` steps; a new goal is then drawn. Only R ≠ 0 and env termination stop bootstrapping
(the buffer scores that), time limits never do. Every `eval_every` steps one metrics row is
written with the greedy success of fixed (layout, goal) pairs (`evaluate`).

Callers seed before building their components (`seeding.seed_everything(config.seed)`), so
network initialisation is reproducible too. GCRL-LTL's training (`ltlx.train.gcrl`) is this method
with reach(p) goals.

This module is also the one place that knows gymnasium's autoreset conventions
(`autoreset_mode`, `final_transition`) and the shape of an open goal segment (`Segment`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from ltlx.agents.exploration_noise import ColoredNoise
from ltlx.agents.goal_samplers import GoalSampler
from ltlx.agents.protocol import Learner
from ltlx.buffers.replay import RewardFn, SegmentReplayBuffer
from ltlx.config.schema import AgentConfig
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import GoalLayout
from ltlx.train.csv_logs import CsvLogs
from ltlx.train.engine import Cadence, LossMeter, Outcomes, ProgressFn, Throughput, UpdateSchedule, run
from ltlx.train.seeding import configure_torch

METRICS_NAME = "metrics.csv"


@dataclass(frozen=True, kw_only=True, slots=True)
class LowLevelConfig:
    """A low-level training run: its budget, goals and evaluation; the learner's update settings
    are the shared `AgentConfig` (the experiment registry's `agent:` section)."""

    total_steps: int
    """Env transitions to collect (summed over sub-envs)."""
    seed: int = 0
    learner: AgentConfig = field(default_factory=AgentConfig)
    """Batch size, learning starts, updates per step, exploration noise, threads (`agent:`)."""
    goal_timeout: int | None = None
    """End a goal (as a truncation) after this many steps; None: only R ≠ 0 or the env ends it."""
    eval_every: int = 10_000
    """Env steps between evaluations (also at step 0 and at the end)."""
    eval_episodes: int = 100
    """Fixed (layout, goal) pairs per evaluation."""
    eval_seed: int = 1_000_000
    """Layout seeds of the evaluation pairs are eval_seed + k."""
    eval_max_steps: int | None = None
    """Step cap per evaluation episode (None: the env's own time limit)."""
    checkpoint_every: int = 50_000
    """Env steps per chunk; every chunk starts with a seeded reset and ends with a checkpoint."""
    save_buffer: bool = True
    """Include the replay buffer in checkpoints (needed for an exact resume)."""

    def __post_init__(self) -> None:
        for name in ("total_steps", "eval_every", "eval_episodes", "checkpoint_every"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.goal_timeout is not None and self.goal_timeout <= 0:
            raise ValueError(f"goal_timeout must be positive or None, got {self.goal_timeout}")


@dataclass(frozen=True, slots=True)
class RunResult:
    steps: int
    metrics_path: Path
    final_eval: Mapping[str, float]


# ---- reading the vector env (the one place that knows gymnasium's autoreset conventions) ----------


def as_vector_env(env: gym.Env[Any, Any] | VectorEnv[Any, Any, Any]) -> VectorEnv[Any, Any, Any]:
    """A single env becomes a one-env SyncVectorEnv (next-step autoreset); vector envs pass through."""
    if isinstance(env, VectorEnv):
        return env
    return gym.vector.SyncVectorEnv([lambda: env], autoreset_mode=AutoresetMode.NEXT_STEP)


def autoreset_mode(env: VectorEnv[Any, Any, Any]) -> AutoresetMode:
    mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    mode = AutoresetMode(mode) if not isinstance(mode, AutoresetMode) else mode
    if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        raise ValueError(f"the training loops need next-step or same-step autoreset, got {mode}")
    return mode


def final_transition(
    mode: AutoresetMode, next_obs: np.ndarray, next_labels: np.ndarray, done: np.ndarray, info: Mapping[str, Any], codec: LabelCodec
) -> tuple[np.ndarray, np.ndarray]:
    """The observation and label each sub-env actually reached this step.

    With same-step autoreset, a sub-env that ended already returns its reset observation; the
    reached one is in info["final_obs"] and its label in info["final_info"]["label"].
    """
    if mode is AutoresetMode.NEXT_STEP or not done.any():
        return next_obs, next_labels
    obs, labels = next_obs.copy(), next_labels.copy()
    final_labels = codec.matrix(info["final_info"]["label"], len(done))
    for i in np.flatnonzero(done):
        obs[i] = info["final_obs"][i]
        labels[i] = final_labels[i]
    return obs, labels


def chunk_seeds(seed: int, chunk: int, num_envs: int) -> list[int]:
    """The reset seeds of every sub-env at the start of chunk `chunk`."""
    return [int(s) for s in np.random.SeedSequence([seed, chunk]).generate_state(num_envs)]


def exploration_noise(
    beta: float | None, length: int, env: VectorEnv[Any, Any, Any], rng: np.random.Generator
) -> ColoredNoise | None:
    """The colored-noise stream for one chunk (seeded from the loop's RNG), or None for the learner's own noise."""
    if beta is None:
        return None
    space = env.single_action_space
    if not isinstance(space, gym.spaces.Box):
        raise ValueError(f"action_noise_beta needs continuous (Box) actions, got {space}")
    return ColoredNoise(beta, env.num_envs, int(np.prod(space.shape)), length, np.random.default_rng(rng.integers(2**63)))


def explore_kwargs(noise: ColoredNoise | None) -> dict[str, np.ndarray]:
    """Keyword arguments of `act(..., explore=True)`: the next ε when the loop draws the noise."""
    return {} if noise is None else {"noise": noise.sample()}


def run_updates(agent: Learner, buffer: SegmentReplayBuffer, schedule: UpdateSchedule, losses: LossMeter, *,
                step: int, collected: int, batch_size: int, rng: np.random.Generator) -> None:  # fmt: skip
    """The off-policy updates owed after `collected` more transitions (shared by every replay learner)."""
    for _ in range(schedule.due(step, collected, ready=len(buffer) > 0)):
        losses.add(agent.update(buffer.sample(batch_size, rng).to_torch(agent.device)))


# ---- evaluation on fixed (layout, goal) pairs ------------------------------------------------------


def evaluation_pairs(
    env: VectorEnv[Any, Any, Any], sampler: GoalSampler, layout: GoalLayout, seed: int, start: int
) -> tuple[np.ndarray, np.ndarray]:
    """Reset `env` to pairs start .. start + num_envs - 1: (observations, encoded goals), as `evaluate` sees them."""
    num_envs = env.num_envs
    obs, info = env.reset(seed=[seed + start + k for k in range(num_envs)])
    labels = LabelCodec(layout.propositions).matrix(info["label"], num_envs)
    goals = layout.encode_many(sampler.sample(np.arange(num_envs), obs, labels, np.random.default_rng([seed, start])))
    return obs, goals


def evaluate(
    env: VectorEnv[Any, Any, Any],
    agent: Learner,
    sampler: GoalSampler,
    layout: GoalLayout,
    reward_fn: RewardFn,
    *,
    episodes: int,
    seed: int,
    max_steps: int | None,
) -> dict[str, float]:
    """Greedy success/violation rates over `episodes` fixed (layout, goal) pairs.

    Pair k is the layout of `env.reset(seed=seed + k)` and a goal drawn by `sampler` from an RNG
    seeded by (seed, first k of its batch), so every evaluation sees the same pairs. An episode
    succeeds on R = 1, violates on R = -1, and fails otherwise (time limit or `max_steps`).
    """
    num_envs, mode = env.num_envs, autoreset_mode(env)
    codec = LabelCodec(layout.propositions)
    outcomes, lengths = [], []
    for start in range(0, episodes, num_envs):
        n = min(num_envs, episodes - start)
        obs, goals = evaluation_pairs(env, sampler, layout, seed, start)
        agent.forget(np.arange(num_envs))
        active = np.arange(num_envs) < n
        outcome = np.zeros(num_envs, dtype=np.float32)
        steps = np.zeros(num_envs, dtype=np.int64)
        t = 0
        while active.any() and (max_steps is None or t < max_steps):
            obs, _, terminated, truncated, info = env.step(agent.act(obs, goals, explore=False, step=0))
            done = terminated | truncated
            _, reached = final_transition(mode, obs, codec.matrix(info["label"], num_envs), done, info, codec)
            reward, goal_done = reward_fn(reached, goals)
            steps[active] += 1
            outcome[active & goal_done] = reward[active & goal_done]
            active &= ~(goal_done | done)
            t += 1
        outcomes.append(outcome[:n])
        lengths.append(steps[:n])
    out, lens = np.concatenate(outcomes), np.concatenate(lengths)
    return {
        "eval/success_rate": float((out > 0).mean()),
        "eval/violation_rate": float((out < 0).mean()),
        "eval/mean_steps": float(lens.mean()),
    }


# ---- open goal segments ----------------------------------------------------------------------------


@dataclass
class Segment:
    """The open goal segment of one sub-env (shared with the explorer)."""

    obs: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    next_obs: list[np.ndarray] = field(default_factory=list)
    labels: list[np.ndarray] = field(default_factory=list)
    start_label: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.labels)

    def append(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray, label: np.ndarray, obs_label: np.ndarray) -> None:
        # copies: vector envs may reuse their output arrays
        if self.start_label is None:
            self.start_label = np.array(obs_label)
        self.obs.append(np.array(obs))
        self.actions.append(np.array(action))
        self.next_obs.append(np.array(next_obs))
        self.labels.append(np.array(label))

    def store(self, buffer: SegmentReplayBuffer, goal: np.ndarray, env_terminated: bool) -> None:
        buffer.add_segment(
            obs=np.stack(self.obs),
            actions=np.stack(self.actions),
            next_obs=np.stack(self.next_obs),
            labels=np.stack(self.labels),
            start_label=self.start_label,
            goal=goal,
            env_terminated=env_terminated,
        )


# ---- the method ------------------------------------------------------------------------------------


class GoalPractice:
    """The engine method of `train_lowlevel`: pursue sampled goals, learn from replay with HER."""

    log_names = (METRICS_NAME,)

    def __init__(
        self,
        env: VectorEnv[Any, Any, Any],
        agent: Learner,
        buffer: SegmentReplayBuffer,
        sampler: GoalSampler,
        config: LowLevelConfig,
        *,
        eval_env: VectorEnv[Any, Any, Any] | None,
        eval_sampler: GoalSampler | None,
        on_evaluate: Callable[[int, Learner], None] | None,
    ) -> None:
        self.env, self.agent, self.buffer, self.sampler, self.config = env, agent, buffer, sampler, config
        self.eval_env, self.eval_sampler, self.on_evaluate = eval_env, eval_sampler or sampler, on_evaluate
        self.layout = buffer.layout
        self.codec = LabelCodec(self.layout.propositions)
        self.mode = autoreset_mode(env)
        self.rng = np.random.default_rng([config.seed, 1])
        self.schedule = UpdateSchedule(config.learner.updates_per_step, config.learner.learning_starts)
        self.losses = LossMeter(agent.loss_names)
        self.goals_ended = Outcomes()
        self.throughput = Throughput()
        self.last_row: dict[str, float] = {}
        self._tick = 0.0

    def bind(self, logs: CsvLogs) -> None:
        self.logs = logs

    def begin_chunk(self, chunk: int, step: int) -> None:
        n = self.env.num_envs
        self.obs, info = self.env.reset(seed=chunk_seeds(self.config.seed, chunk, n))
        self.agent.forget(np.arange(n))
        self.labels = self.codec.matrix(info["label"], n)
        self.goals = self.layout.encode_many(self.sampler.sample(np.arange(n), self.obs, self.labels, self.rng))
        self.segments = [Segment() for _ in range(n)]
        self.resetting = np.zeros(n, dtype=bool)  # next-step autoreset: this step only resets the sub-env
        self.noise = exploration_noise(self.config.learner.action_noise_beta, self.config.learner.action_noise_length, self.env, self.rng)

    def collect(self, step: int) -> int:
        self._tick = time.perf_counter()
        n, timeout = self.env.num_envs, self.config.goal_timeout
        actions = self.agent.act(self.obs, self.goals, explore=True, step=step, **explore_kwargs(self.noise))
        next_obs, _, terminated, truncated, info = self.env.step(actions)
        done = terminated | truncated
        next_labels = self.codec.matrix(info["label"], n)
        reached_obs, reached_labels = final_transition(self.mode, next_obs, next_labels, done, info, self.codec)
        reward, goal_done = self.buffer.reward_fn(reached_labels, self.goals)
        need_goal: list[int] = []
        stored = 0
        for i in range(n):
            if self.resetting[i]:
                self.resetting[i] = False
                need_goal.append(i)
                self.agent.forget(np.array([i]))
                continue
            segment = self.segments[i]
            segment.append(self.obs[i], actions[i], reached_obs[i], reached_labels[i], self.labels[i])
            stored += 1
            if goal_done[i] or done[i] or (timeout is not None and len(segment) >= timeout):
                segment.store(self.buffer, self.goals[i], env_terminated=bool(terminated[i]))
                self.segments[i] = Segment()
                self.goals_ended.add(success=bool(reward[i] > 0), violation=bool(reward[i] < 0))
                if done[i] and self.mode is AutoresetMode.NEXT_STEP:
                    self.resetting[i] = True
                else:
                    need_goal.append(i)
                    if done[i]:
                        self.agent.forget(np.array([i]))
        if need_goal:
            ids = np.array(need_goal)
            self.goals[ids] = self.layout.encode_many(self.sampler.sample(ids, next_obs[ids], next_labels[ids], self.rng))
        self.obs, self.labels = next_obs, next_labels
        return stored

    def learn(self, step: int, collected: int) -> None:
        run_updates(self.agent, self.buffer, self.schedule, self.losses, step=step, collected=collected,
                    batch_size=self.config.learner.batch_size, rng=self.rng)  # fmt: skip
        self.throughput.add(time.perf_counter() - self._tick)

    def report(self, step: int, *, log: bool, evaluate: bool) -> None:
        """One metrics row, with the fixed-pair evaluation in it: this method logs and evaluates on
        one cadence (`eval_every`)."""
        goals, cfg = self.goals_ended, self.config
        row: dict[str, float] = {"step": step, "train/segments": goals.ended}
        row["train/success_rate"] = goals.success_rate()
        row["train/violation_rate"] = goals.violation_rate()
        if self.eval_env is not None:
            row.update(evaluate_fixed_pairs(self, cfg))
        if self.on_evaluate is not None:
            self.on_evaluate(step, self.agent)
        row.update(self.losses.means())
        row["time/train_s"] = self.throughput.elapsed_s
        row["time/train_steps_per_s"] = self.throughput.steps_per_s(step)
        self.logs.append(METRICS_NAME, row)
        self.goals_ended = Outcomes()
        self.losses.reset()
        self.throughput.row_written(step)
        self.last_row = row

    def end_chunk(self, step: int) -> None:
        for i, segment in enumerate(self.segments):
            if len(segment):
                segment.store(self.buffer, self.goals[i], env_terminated=False)

    def finish(self, step: int) -> None:
        pass

    def status(self) -> Mapping[str, Any]:
        return {"success": self.last_row.get("eval/success_rate", float("nan"))}

    def state_dict(self) -> dict[str, Any]:
        state: dict[str, Any] = {
            "agent": self.agent.state_dict(),
            "method": {
                "goals_ended": asdict(self.goals_ended), "throughput": asdict(self.throughput),
                "losses": self.losses.state_dict(), "updates_owed": self.schedule.owed,
            },  # fmt: skip
            "config": _plain(asdict(self.config)),
        }
        if self.config.save_buffer:
            state["buffer"] = self.buffer.state_dict()
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.agent.load_state_dict(state["agent"])
        if "buffer" in state:
            self.buffer.load_state_dict(state["buffer"])
        method = state["method"]
        self.goals_ended, self.throughput = Outcomes(**method["goals_ended"]), Throughput(**method["throughput"])
        self.losses.load_state_dict(method["losses"])
        self.schedule.owed = float(method["updates_owed"])

    def on_checkpoint(self, run_dir: Path, step: int) -> None:
        pass


def evaluate_fixed_pairs(method: GoalPractice, cfg: LowLevelConfig) -> dict[str, float]:
    assert method.eval_env is not None
    return evaluate(method.eval_env, method.agent, method.eval_sampler, method.layout, method.buffer.reward_fn,
                    episodes=cfg.eval_episodes, seed=cfg.eval_seed, max_steps=cfg.eval_max_steps)  # fmt: skip


def _plain(value: Any) -> Any:
    """Config values as checkpoint-safe plain data (enums by value)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return getattr(value, "value", value)


def train_lowlevel(
    env: gym.Env[Any, Any] | VectorEnv[Any, Any, Any],
    agent: Learner,
    buffer: SegmentReplayBuffer,
    sampler: GoalSampler,
    config: LowLevelConfig,
    *,
    run_dir: str | Path,
    eval_env: VectorEnv[Any, Any, Any] | gym.Env[Any, Any] | None = None,
    eval_sampler: GoalSampler | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    on_evaluate: Callable[[int, Learner], None] | None = None,
) -> RunResult:
    """Train `agent` on goals from `sampler`; see the module docstring. Returns the last evaluation.

    `on_evaluate(env_step, agent)` runs at every evaluation point after the goal evaluation (GCRL-LTL
    evaluates its LTL suite there); it must leave the training RNGs alone, so that a resumed run,
    whose hook may skip evaluations already on disk, continues as if never stopped."""
    configure_torch(config.learner.num_threads)
    method = GoalPractice(
        as_vector_env(env), agent, buffer, sampler, config, eval_env=None if eval_env is None else as_vector_env(eval_env),
        eval_sampler=eval_sampler, on_evaluate=on_evaluate,
    )  # fmt: skip
    cadence = Cadence(total_steps=config.total_steps, checkpoint_every=config.checkpoint_every,
                      log_every=config.eval_every, eval_every=config.eval_every)  # fmt: skip
    outcome = run(method, cadence, run_dir=run_dir, resume=resume, progress=progress, map_location=agent.device)
    return RunResult(steps=outcome.steps, metrics_path=Path(run_dir) / METRICS_NAME, final_eval=method.last_row)
