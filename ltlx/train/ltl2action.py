"""LTL2Action's training loop: PPO on tasks from its own task sampler, rewards +1 / −1 by progression.

Reads top to bottom. Training is split into chunks of `checkpoint_every` PPO updates; each chunk
resets every sub-env from seeds derived from (seed, chunk), draws its tasks from a
`random.Random` seeded the same way, and ends with an atomic checkpoint (networks, optimiser,
torch/NumPy RNG states, counters). A run resumed after a kill therefore repeats exactly what the
uninterrupted run did from the last checkpoint on, and writes the same metrics rows.

Per step, every sub-env's formula is progressed by the label of the state reached: `true` gives
reward +1 and ends the task, `false` gives −1 and ends it, anything else 0 (LTL2Action's
wrapper). An ended task, or an env termination / truncation, resets that sub-env (the vector env
runs with autoreset disabled) and draws a new formula, progressed by the new first label.

LTL2Action is trained on the task distribution (`Until_1_2_1_1` on ZoneEnv): unlike ltlx's
explorer, it is told which tasks it will be tested on.

metrics.csv: one row per PPO update (and one at step 0), flushed per row; `eval/*` columns come
from the injected `evaluate` callback at step 0, every `eval_every` steps and at the end.
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode, VectorEnv

from ltlx.baselines.ltl2action.policy import CHECKPOINT_NAME, LTL2ActionConfig, LTL2ActionTaskPolicy, agent_metadata
from ltlx.baselines.ltl2action.ppo import LTL2ActionAgent, Rollout, gae
from ltlx.ltl.formula import FALSE, TRUE, Formula
from ltlx.ltl.ltl2action_progression import progress
from ltlx.ltl.samplers import UntilSampler
from ltlx.train.checkpoint import load_checkpoint, save_checkpoint
from ltlx.train.lowlevel import METRICS_NAME, CsvLog, ProgressFn, RunResult, read_labels
from ltlx.train.seeding import configure_torch, restore_rng_state, rng_state, seed_everything

EvaluateFn = Callable[[LTL2ActionTaskPolicy], Mapping[str, float]]
"""Runs the evaluation protocol on a policy; returns `eval/*` metrics."""


def make_task_env(gym_id: str, num_envs: int, **kwargs: Any) -> VectorEnv[Any, Any, Any]:
    """A vector env with autoreset disabled (the loop resets sub-envs itself when their task ends)."""
    spec = gym.spec(gym_id)
    if spec.vector_entry_point is not None:
        return gym.make_vec(gym_id, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode=AutoresetMode.DISABLED, **kwargs)
    return gym.vector.SyncVectorEnv([lambda: gym.make(gym_id, **kwargs) for _ in range(num_envs)], autoreset_mode=AutoresetMode.DISABLED)


@dataclass
class _LoopState:
    step: int = 0
    updates: int = 0
    chunk: int = 0
    rows: int = 0
    last_eval_step: int = -1
    elapsed_s: float = 0.0
    episodes: int = 0
    successes: int = 0
    violations: int = 0
    return_sum: float = 0.0
    length_sum: int = 0
    loss_sums: dict[str, float] = field(default_factory=dict)
    loss_counts: int = 0
    steps_at_last_row: int = 0
    time_since_row: float = 0.0


class _Tasks:
    """Per sub-env: the current progressed formula, its return and length so far."""

    def __init__(self, sampler: UntilSampler, rng: random.Random, propositions: tuple[str, ...], resamples: int, n: int) -> None:
        self.sampler, self.rng, self.props, self.resamples = sampler, rng, propositions, resamples
        self.formulas: list[Formula] = [TRUE] * n
        self.lengths = np.zeros(n, dtype=np.int64)

    def new(self, i: int, label: np.ndarray) -> None:
        true = frozenset(p for p, v in zip(self.props, label, strict=True) if v)
        for _ in range(self.resamples + 1):
            f = progress(self.sampler.sample(self.rng), true)
            if f not in (TRUE, FALSE):
                break
        self.formulas[i] = f
        self.lengths[i] = 0


def train_ltl2action(
    env: VectorEnv[Any, Any, Any],
    config: LTL2ActionConfig,
    *,
    propositions: Sequence[str],
    total_steps: int,
    seed: int,
    run_dir: str | Path,
    eval_every: int = 50_000,
    evaluate: EvaluateFn | None = None,
    resume: bool = False,
    progress_fn: ProgressFn | None = None,
    device: str = "cpu",
) -> RunResult:
    """Train LTL2Action on `env` (autoreset disabled, see `make_task_env`); see the module docstring."""
    cfg, ppo = config, config.ppo
    configure_torch(cfg.num_threads)
    if env.num_envs != ppo.num_envs:
        raise ValueError(f"env has {env.num_envs} sub-envs but ppo.num_envs is {ppo.num_envs}")
    if env.metadata.get("autoreset_mode") is not AutoresetMode.DISABLED:
        raise ValueError("train_ltl2action needs a vector env with autoreset disabled (make_task_env)")
    props = tuple(propositions)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    n, steps_per_rollout = ppo.num_envs, ppo.frames_per_proc
    obs_space, act_space = env.single_observation_space, env.single_action_space
    discrete = isinstance(act_space, gym.spaces.Discrete)
    obs_dim = int(np.prod(obs_space.shape))
    action_dim = int(act_space.n) if discrete else int(np.prod(act_space.shape))

    seed_everything(seed)
    agent = LTL2ActionAgent(obs_dim, props, action_dim=action_dim, discrete=discrete, config=ppo, device=device)
    sampler = UntilSampler.from_name(cfg.sampler, props)
    state = _LoopState()
    ckpt_path = run_dir / CHECKPOINT_NAME
    if resume and ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, map_location=agent.device)
        agent.load_state_dict(ckpt["agent"])
        restore_rng_state(ckpt["rng"], np.random.default_rng())
        state = _LoopState(**ckpt["loop"])
    metrics = CsvLog(run_dir / METRICS_NAME, keep_rows=state.rows)
    num_updates = -(-total_steps // ppo.rollout_size)

    def policy() -> LTL2ActionTaskPolicy:
        return LTL2ActionTaskPolicy(agent, props, env_step=state.step, seed=seed, run=run_dir.name)

    last_row: dict[str, float] = {}

    def write_row(with_eval: bool) -> None:
        nonlocal last_row
        eps = state.episodes
        row: dict[str, float] = {"step": state.step, "updates": state.updates, "train/episodes": eps}
        row["train/success_rate"] = state.successes / eps if eps else float("nan")
        row["train/violation_rate"] = state.violations / eps if eps else float("nan")
        row["train/mean_return"] = state.return_sum / eps if eps else float("nan")
        row["train/mean_length"] = state.length_sum / eps if eps else float("nan")
        for k in agent.loss_names:
            row[k] = state.loss_sums[k] / state.loss_counts if state.loss_counts else float("nan")
        row["time/train_s"] = state.elapsed_s
        row["time/train_steps_per_s"] = (state.step - state.steps_at_last_row) / state.time_since_row if state.time_since_row > 0 else float("nan")
        if evaluate is not None and with_eval:
            row.update(evaluate(policy()))
            state.last_eval_step = state.step
        metrics.append(row)
        state.rows += 1
        state.episodes = state.successes = state.violations = state.length_sum = 0
        state.return_sum, state.loss_sums, state.loss_counts = 0.0, {}, 0
        state.steps_at_last_row, state.time_since_row = state.step, 0.0
        last_row = row

    def checkpoint() -> None:
        save_checkpoint(ckpt_path, {
            "agent": agent.state_dict(), "rng": rng_state(np.random.default_rng()), "loop": asdict(state),
            "meta": agent_metadata(agent, obs_dim, action_dim, discrete), "ppo_config": asdict(ppo),
            "config": {"sampler": cfg.sampler, "checkpoint_every": cfg.checkpoint_every}, "seed": seed,
        })  # fmt: skip

    if state.rows == 0:
        write_row(with_eval=True)

    low, high = (None, None) if discrete else (act_space.low, act_space.high)
    while state.updates < num_updates:
        chunk_end = min((state.chunk + 1) * cfg.checkpoint_every, num_updates)
        chunk_seed = int(np.random.SeedSequence([seed, state.chunk]).generate_state(1)[0])
        task_rng, batch_rng = random.Random(chunk_seed), np.random.default_rng([seed, state.chunk, 1])
        obs, info = env.reset(seed=[task_rng.randrange(2**31) for _ in range(n)])
        obs = np.array(obs, dtype=np.float32).reshape(n, obs_dim)
        tasks = _Tasks(sampler, task_rng, props, cfg.max_task_resamples, n)
        labels = read_labels(info["label"], props, n)
        for i in range(n):
            tasks.new(i, labels[i])
        returns_so_far = np.zeros(n)

        while state.updates < chunk_end:
            tick = time.perf_counter()
            # --- collect one rollout of frames_per_proc steps per sub-env ---
            buf_obs = np.zeros((steps_per_rollout, n, obs_dim), dtype=np.float32)
            buf_actions: list[np.ndarray] = []
            buf_logp = np.zeros((steps_per_rollout, n), dtype=np.float32)
            buf_values = np.zeros((steps_per_rollout, n), dtype=np.float32)
            buf_rewards = np.zeros((steps_per_rollout, n), dtype=np.float32)
            buf_dones = np.zeros((steps_per_rollout, n), dtype=bool)
            buf_formulas: list[Formula] = []
            for t in range(steps_per_rollout):
                actions, logp, values = agent.act(obs, tasks.formulas, deterministic=False)
                buf_obs[t], buf_logp[t], buf_values[t] = obs, logp, values
                buf_actions.append(actions)
                buf_formulas.extend(tasks.formulas)
                env_actions = actions if discrete else np.clip(actions, low, high)
                next_obs, _, terminated, truncated, info = env.step(env_actions)
                next_obs = np.array(next_obs, dtype=np.float32).reshape(n, obs_dim)
                labels = read_labels(info["label"], props, n)
                ended = np.zeros(n, dtype=bool)
                for i in range(n):
                    f = progress(tasks.formulas[i], frozenset(p for p, v in zip(props, labels[i], strict=True) if v))
                    reward = 1.0 if f == TRUE else -1.0 if f == FALSE else 0.0
                    buf_rewards[t, i] = reward
                    tasks.formulas[i] = f
                    tasks.lengths[i] += 1
                    returns_so_far[i] += reward
                    ended[i] = reward != 0.0 or bool(terminated[i]) or bool(truncated[i])
                    if ended[i]:
                        state.episodes += 1
                        state.successes += int(reward > 0)
                        state.violations += int(reward < 0)
                        state.return_sum += returns_so_far[i]
                        state.length_sum += int(tasks.lengths[i])
                        returns_so_far[i] = 0.0
                buf_dones[t] = ended
                if ended.any():
                    seeds = [task_rng.randrange(2**31) if e else None for e in ended]
                    reset_obs, reset_info = env.reset(seed=seeds, options={"reset_mask": ended.copy()})
                    reset_obs = np.asarray(reset_obs, dtype=np.float32).reshape(n, obs_dim)
                    reset_labels = read_labels(reset_info["label"], props, n)
                    for i in np.flatnonzero(ended):
                        next_obs[i] = reset_obs[i]
                        tasks.new(int(i), reset_labels[i])
                obs = next_obs

            # --- advantages and the PPO update ---
            last_value = torch.as_tensor(agent.value(obs, tasks.formulas))
            adv, ret = gae(torch.as_tensor(buf_rewards), torch.as_tensor(buf_values), torch.as_tensor(buf_dones), last_value, ppo.gamma, ppo.gae_lambda)
            dev = agent.device
            rollout = Rollout(
                obs=torch.as_tensor(buf_obs.reshape(-1, obs_dim), device=dev),
                formulas=tuple(buf_formulas),
                actions=torch.as_tensor(np.stack(buf_actions).reshape(steps_per_rollout * n, *(() if discrete else (action_dim,))), device=dev),
                log_probs=torch.as_tensor(buf_logp.reshape(-1), device=dev),
                values=torch.as_tensor(buf_values.reshape(-1), device=dev),
                advantages=adv.reshape(-1).to(dev),
                returns=ret.reshape(-1).to(dev),
            )
            for k, v in agent.update(rollout, batch_rng).items():
                state.loss_sums[k] = state.loss_sums.get(k, 0.0) + v
            state.loss_counts += 1
            state.updates += 1
            state.step += steps_per_rollout * n
            spent = time.perf_counter() - tick
            state.elapsed_s += spent
            state.time_since_row += spent
            due = state.step // eval_every > max(state.last_eval_step, 0) // eval_every or state.updates == num_updates
            write_row(with_eval=due)
            if progress_fn is not None:
                progress_fn(state.step, last_row)

        state.chunk += 1
        checkpoint()

    return RunResult(steps=state.step, metrics_path=run_dir / METRICS_NAME, final_eval=last_row)
