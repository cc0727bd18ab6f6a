"""The collection + update loop of the goal-conditioned low-level learner (§2, §3.1).

`train_lowlevel` reads top to bottom: for each chunk of `checkpoint_every` env steps it resets
every sub-env from seeds derived from (seed, chunk), collects goal segments with a pluggable
goal sampler, stores finished segments in the replay buffer, runs gradient updates, evaluates on
fixed (layout, goal) pairs, appends one metrics row per evaluation to `metrics.csv` (flushed per
row), and checkpoints at the chunk's end. Because every chunk starts from a fresh reset, a run
resumed from the checkpoint of chunk k repeats exactly what the uninterrupted run did after
chunk k (given the saved buffer), without having to snapshot simulator state.

Goal logic: a goal ends when R ≠ 0 (success or violation), when the env terminates or
truncates, or after `goal_timeout` steps; only R ≠ 0 and env termination stop bootstrapping
(the buffer scores that), time limits never do.

Callers seed before building their components (`seeding.seed_everything(config.seed)`), so
network initialisation is reproducible too.
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode, VectorEnv

from ltlx.agents.exploration_noise import ColoredNoise
from ltlx.agents.goal_samplers import GoalSampler
from ltlx.buffers.replay import Batch, RewardFn, SegmentReplayBuffer
from ltlx.taskgraph.goals import GoalLayout
from ltlx.train.checkpoint import load_checkpoint, save_checkpoint
from ltlx.train.seeding import configure_torch, restore_rng_state, rng_state

CHECKPOINT_NAME = "checkpoint.pt"
METRICS_NAME = "metrics.csv"

ProgressFn = Callable[[int, Mapping[str, float]], None]
"""Called after every vector step with (env steps so far, the latest metrics row or {})."""


class GoalConditionedLearner(Protocol):
    """What the loop needs from SACAgent / DQNAgent."""

    device: torch.device
    loss_names: tuple[str, ...]
    """The keys of `update`'s result, so metrics.csv has fixed columns from the first row."""

    def act(self, obs: np.ndarray, goal: np.ndarray, *, explore: bool, step: int, **noise: np.ndarray) -> np.ndarray:
        """`noise`: `noise=ε` from the loop's colored-noise stream, passed only when one is configured."""
        ...
    def update(self, batch: Batch[torch.Tensor]) -> dict[str, float]: ...
    def state_dict(self) -> dict[str, Any]: ...
    def load_state_dict(self, state: dict[str, Any]) -> None: ...


@dataclass(frozen=True, kw_only=True, slots=True)
class LowLevelConfig:
    total_steps: int
    """Env transitions to collect (summed over sub-envs)."""
    seed: int = 0
    batch_size: int = 256
    learning_starts: int = 1_000
    """Env steps collected before the first gradient update."""
    updates_per_step: float = 1.0
    """Gradient updates per collected env transition (fractions accumulate: 0.25 = one per 4)."""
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
    num_threads: int = 2
    """torch.set_num_threads; the dev machines have 2 shared cores."""
    action_noise_beta: float | None = None
    """Continuous actions only: explore with colored noise of spectrum 1 / f^β (0 white, 1 pink,
    2 red; see agents/exploration_noise.py) drawn by the loop; None lets the learner draw its own."""
    action_noise_length: int = 1_000
    """Steps per colored-noise sequence (its lowest frequency); a ZoneEnv episode is 1000 steps."""

    def __post_init__(self) -> None:
        for name in ("total_steps", "batch_size", "eval_every", "eval_episodes", "checkpoint_every", "num_threads"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.updates_per_step < 0 or self.learning_starts < 0:
            raise ValueError("updates_per_step and learning_starts must be non-negative")
        if self.goal_timeout is not None and self.goal_timeout <= 0:
            raise ValueError(f"goal_timeout must be positive or None, got {self.goal_timeout}")
        if self.action_noise_beta is not None and self.action_noise_beta < 0:
            raise ValueError(f"action_noise_beta must be >= 0 or None, got {self.action_noise_beta}")
        if self.action_noise_length < 2:
            raise ValueError(f"action_noise_length must be at least 2, got {self.action_noise_length}")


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
        raise ValueError(f"the low-level loop needs next-step or same-step autoreset, got {mode}")
    return mode


def read_labels(label_info: Any, propositions: tuple[str, ...], num_envs: int) -> np.ndarray:
    """info["label"] of a vector env as bool (N, P): a bool array as is, or one tuple of true props per sub-env."""
    arr = np.asarray(label_info) if not isinstance(label_info, np.ndarray) else label_info
    if arr.dtype == bool and arr.shape == (num_envs, len(propositions)):
        return arr.copy()
    index = {p: k for k, p in enumerate(propositions)}
    out = np.zeros((num_envs, len(propositions)), dtype=bool)
    for i, label in enumerate(label_info):
        for p in label or ():
            out[i, index[p]] = True
    return out


def final_transition(
    mode: AutoresetMode, next_obs: np.ndarray, next_labels: np.ndarray, done: np.ndarray, info: Mapping[str, Any], propositions: tuple[str, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """The observation and label each sub-env actually reached this step.

    With same-step autoreset, a sub-env that ended already returns its reset observation; the
    reached one is in info["final_obs"] and its label in info["final_info"]["label"].
    """
    if mode is AutoresetMode.NEXT_STEP or not done.any():
        return next_obs, next_labels
    obs, labels = next_obs.copy(), next_labels.copy()
    final_labels = read_labels(info["final_info"]["label"], propositions, len(done))
    for i in np.flatnonzero(done):
        obs[i] = info["final_obs"][i]
        labels[i] = final_labels[i]
    return obs, labels


# ---- evaluation on fixed (layout, goal) pairs ------------------------------------------------------


def evaluation_pairs(
    env: VectorEnv[Any, Any, Any], sampler: GoalSampler, layout: GoalLayout, seed: int, start: int
) -> tuple[np.ndarray, np.ndarray]:
    """Reset `env` to pairs start .. start + num_envs - 1: (observations, encoded goals), as `evaluate` sees them."""
    num_envs = env.num_envs
    obs, info = env.reset(seed=[seed + start + k for k in range(num_envs)])
    labels = read_labels(info["label"], layout.propositions, num_envs)
    goals = layout.encode_many(sampler.sample(np.arange(num_envs), obs, labels, np.random.default_rng([seed, start])))
    return obs, goals


def evaluate(
    env: VectorEnv[Any, Any, Any],
    agent: GoalConditionedLearner,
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
    outcomes, lengths = [], []
    for start in range(0, episodes, num_envs):
        n = min(num_envs, episodes - start)
        obs, goals = evaluation_pairs(env, sampler, layout, seed, start)
        active = np.arange(num_envs) < n
        outcome = np.zeros(num_envs, dtype=np.float32)
        steps = np.zeros(num_envs, dtype=np.int64)
        t = 0
        while active.any() and (max_steps is None or t < max_steps):
            obs, _, terminated, truncated, info = env.step(agent.act(obs, goals, explore=False, step=0))
            done = terminated | truncated
            _, reached = final_transition(mode, obs, read_labels(info["label"], layout.propositions, num_envs), done, info, layout.propositions)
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


# ---- bookkeeping ---------------------------------------------------------------------------------


@dataclass
class Segment:
    """The open goal segment of one sub-env (shared with the explorer's loop)."""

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


@dataclass
class _LoopState:
    """Everything the loop carries between chunks; saved in checkpoints."""

    step: int = 0
    chunk: int = 0
    rows: int = 0
    updates_owed: float = 0.0
    last_eval_step: int = -1
    elapsed_s: float = 0.0
    segments: int = 0
    successes: int = 0
    violations: int = 0
    loss_sums: dict[str, float] = field(default_factory=dict)
    loss_counts: int = 0
    steps_at_last_row: int = 0
    train_time_since_row: float = 0.0

    def record_losses(self, losses: Mapping[str, float]) -> None:
        for k, v in losses.items():
            self.loss_sums[k] = self.loss_sums.get(k, 0.0) + v
        self.loss_counts += 1


class CsvLog:
    """A CSV log (metrics.csv and the like): flushed per row; columns fixed by the first row;
    on resume, rows beyond `keep_rows` (written after the checkpoint) are dropped."""

    def __init__(self, path: Path, keep_rows: int) -> None:
        self.path = path
        self.fieldnames: list[str] | None = None
        if path.exists():
            # On resume, drop rows written after the checkpoint: the resumed run writes them again.
            with path.open(newline="") as f:
                rows = list(csv.DictReader(f))
            if rows:
                self.fieldnames = list(rows[0].keys())
            with path.open("w", newline="") as f:
                if self.fieldnames is not None:
                    writer = csv.DictWriter(f, fieldnames=self.fieldnames)
                    writer.writeheader()
                    writer.writerows(rows[:keep_rows])
        elif keep_rows:
            raise FileNotFoundError(f"{path} is missing but the checkpoint counts {keep_rows} rows")

    def append(self, row: Mapping[str, float]) -> None:
        new = self.fieldnames is None
        if new:
            self.fieldnames = list(row.keys())
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.fieldnames, restval="")
            if new:
                writer.writeheader()
            writer.writerow(row)
            f.flush()




def chunk_seeds(seed: int, chunk: int, num_envs: int) -> list[int]:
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


# ---- the loop ------------------------------------------------------------------------------------


def train_lowlevel(
    env: gym.Env[Any, Any] | VectorEnv[Any, Any, Any],
    agent: GoalConditionedLearner,
    buffer: SegmentReplayBuffer,
    sampler: GoalSampler,
    config: LowLevelConfig,
    *,
    run_dir: str | Path,
    eval_env: VectorEnv[Any, Any, Any] | gym.Env[Any, Any] | None = None,
    eval_sampler: GoalSampler | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    on_evaluate: Callable[[int, GoalConditionedLearner], None] | None = None,
) -> RunResult:
    """Train `agent` on goals from `sampler`; see the module docstring. Returns the last evaluation.

    `on_evaluate(env_step, agent)` runs at every evaluation point after the goal evaluation (GCRL-LTL
    evaluates its LTL suite there); it must leave the training RNGs alone, so that a resumed run,
    whose hook may skip evaluations already on disk, continues as if never stopped."""
    cfg = config
    configure_torch(cfg.num_threads)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    layout = buffer.layout
    props = layout.propositions
    venv = as_vector_env(env)
    eval_venv = None if eval_env is None else as_vector_env(eval_env)
    eval_sampler = eval_sampler or sampler
    num_envs, mode = venv.num_envs, autoreset_mode(venv)
    rng = np.random.default_rng([cfg.seed, 1])
    state = _LoopState()

    # --- resume: networks, optimisers, buffer, RNG states and counters from the last chunk end ---
    ckpt_path = run_dir / CHECKPOINT_NAME
    if resume and ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, map_location=agent.device)
        agent.load_state_dict(ckpt["agent"])
        if "buffer" in ckpt:
            buffer.load_state_dict(ckpt["buffer"])
        restore_rng_state(ckpt["rng"], rng)
        state = _LoopState(**ckpt["loop"])
    metrics = CsvLog(run_dir / METRICS_NAME, keep_rows=state.rows)

    def checkpoint() -> None:
        payload: dict[str, Any] = {
            "agent": agent.state_dict(),
            "rng": rng_state(rng),
            "loop": asdict(state),
            "config": asdict(cfg),
        }
        if cfg.save_buffer:
            payload["buffer"] = buffer.state_dict()
        save_checkpoint(ckpt_path, payload)

    last_row: dict[str, float] = {}

    def write_row() -> None:
        nonlocal last_row
        row: dict[str, float] = {"step": state.step, "train/segments": state.segments}
        row["train/success_rate"] = state.successes / state.segments if state.segments else float("nan")
        row["train/violation_rate"] = state.violations / state.segments if state.segments else float("nan")
        if eval_venv is not None:
            row.update(
                evaluate(eval_venv, agent, eval_sampler, layout, buffer.reward_fn, episodes=cfg.eval_episodes, seed=cfg.eval_seed, max_steps=cfg.eval_max_steps)
            )
        if on_evaluate is not None:
            on_evaluate(state.step, agent)
        for k in agent.loss_names:
            row[k] = state.loss_sums[k] / state.loss_counts if state.loss_counts else float("nan")
        steps_done = state.step - state.steps_at_last_row
        row["time/train_s"] = state.elapsed_s
        row["time/train_steps_per_s"] = steps_done / state.train_time_since_row if state.train_time_since_row > 0 else float("nan")
        metrics.append(row)
        state.rows += 1
        state.last_eval_step = state.step
        state.segments = state.successes = state.violations = 0
        state.loss_sums, state.loss_counts = {}, 0
        state.steps_at_last_row, state.train_time_since_row = state.step, 0.0
        last_row = row

    if state.rows == 0:
        write_row()  # the untrained policy, at step 0

    while state.step < cfg.total_steps:
        chunk_end = min((state.chunk + 1) * cfg.checkpoint_every, cfg.total_steps)
        obs, info = venv.reset(seed=chunk_seeds(cfg.seed, state.chunk, num_envs))
        labels = read_labels(info["label"], props, num_envs)
        goals = layout.encode_many(sampler.sample(np.arange(num_envs), obs, labels, rng))
        segments = [Segment() for _ in range(num_envs)]
        resetting = np.zeros(num_envs, dtype=bool)  # next-step autoreset: this step only resets the sub-env
        noise = exploration_noise(cfg.action_noise_beta, cfg.action_noise_length, venv, rng)

        while state.step < chunk_end:
            tick = time.perf_counter()
            # --- collect one vector step ---
            actions = agent.act(obs, goals, explore=True, step=state.step, **explore_kwargs(noise))
            next_obs, _, terminated, truncated, info = venv.step(actions)
            done = terminated | truncated
            next_labels = read_labels(info["label"], props, num_envs)
            reached_obs, reached_labels = final_transition(mode, next_obs, next_labels, done, info, props)
            reward, goal_done = buffer.reward_fn(reached_labels, goals)

            need_goal: list[int] = []
            stored = 0
            for i in range(num_envs):
                if resetting[i]:
                    resetting[i] = False
                    need_goal.append(i)
                    continue
                segments[i].append(obs[i], actions[i], reached_obs[i], reached_labels[i], labels[i])
                stored += 1
                timed_out = cfg.goal_timeout is not None and len(segments[i]) >= cfg.goal_timeout
                if goal_done[i] or done[i] or timed_out:
                    segments[i].store(buffer, goals[i], env_terminated=bool(terminated[i]))
                    segments[i] = Segment()
                    state.segments += 1
                    state.successes += int(reward[i] > 0)
                    state.violations += int(reward[i] < 0)
                    if done[i] and mode is AutoresetMode.NEXT_STEP:
                        resetting[i] = True
                    else:
                        need_goal.append(i)
            if need_goal:
                ids = np.array(need_goal)
                goals[ids] = layout.encode_many(sampler.sample(ids, next_obs[ids], next_labels[ids], rng))
            obs, labels = next_obs, next_labels
            state.step += stored

            # --- gradient updates, `updates_per_step` per collected transition ---
            if state.step >= cfg.learning_starts and len(buffer) > 0:
                state.updates_owed += stored * cfg.updates_per_step
                while state.updates_owed >= 1.0:
                    batch = buffer.sample(cfg.batch_size, rng).to_torch(agent.device)
                    state.record_losses(agent.update(batch))
                    state.updates_owed -= 1.0
            spent = time.perf_counter() - tick
            state.elapsed_s += spent
            state.train_time_since_row += spent

            # --- evaluation and metrics row ---
            if state.step // cfg.eval_every > state.last_eval_step // cfg.eval_every:
                write_row()
            if progress is not None:
                progress(state.step, last_row)

        # --- chunk end: open segments are stored as truncated, then checkpoint ---
        for i in range(num_envs):
            if len(segments[i]):
                segments[i].store(buffer, goals[i], env_terminated=False)
        state.chunk += 1
        if state.step >= cfg.total_steps and state.last_eval_step != state.step:
            write_row()
        checkpoint()

    return RunResult(steps=state.step, metrics_path=run_dir / METRICS_NAME, final_eval=last_row)
