"""LTL2Action's training method: PPO on tasks from its own task sampler, rewards +1 / −1 by progression.

`train_ltl2action` runs `PpoOnTasks` on the run engine (`ltlx.train.engine`). One collection is
one PPO rollout of `frames_per_proc` steps per sub-env followed by its update, so chunks
(`checkpoint_every` env steps, rounded up to whole rollouts) hold whole updates. Each chunk resets
every sub-env from seeds derived from (seed, chunk) and draws its tasks from a `random.Random`
seeded the same way, so a resumed run repeats exactly what the uninterrupted run did.

Per step, every sub-env's formula is progressed by the label of the state reached: `true` gives
reward +1 and ends the task, `false` gives −1 and ends it, anything else 0 (LTL2Action's
wrapper). An ended task, or an env termination / truncation, resets that sub-env (the vector env
runs with autoreset disabled) and draws a new formula, progressed by the new first label.

LTL2Action is trained on the task distribution (`Until_1_2_1_1` on ZoneEnv): unlike ltlx's
explorer, it is told which tasks it will be tested on.

metrics.csv: one row per PPO update (and one at step 0); the injected `evaluator(step, policy)`
runs at step 0, every `eval_every` steps and at the end, as for every method.
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode, VectorEnv

from ltlx.baselines.ltl2action.config import LTL2ActionConfig
from ltlx.baselines.ltl2action.policy import LTL2ActionTaskPolicy, agent_metadata
from ltlx.baselines.ltl2action.ppo import LTL2ActionAgent, Rollout, gae
from ltlx.ltl.formula import TRUE, FALSE, Formula
from ltlx.ltl.labels import LabelCodec
from ltlx.ltl.ltl2action_progression import progress
from ltlx.ltl.samplers import UntilSampler
from ltlx.train.csv_logs import CsvLogs
from ltlx.train.engine import Cadence, LossMeter, Outcomes, ProgressFn, RunOutcome, Throughput, run
from ltlx.train.seeding import configure_torch, seed_everything

METRICS_NAME = "metrics.csv"

Evaluator = Callable[[int, LTL2ActionTaskPolicy], None]
"""evaluator(env_step, policy): runs the evaluation protocol on the current policy."""


class _Tasks:
    """Per sub-env: the current progressed formula and its length so far."""

    def __init__(self, sampler: UntilSampler, rng: random.Random, codec: LabelCodec, resamples: int, n: int) -> None:
        self.sampler, self.rng, self.codec, self.resamples = sampler, rng, codec, resamples
        self.formulas: list[Formula] = [TRUE] * n
        self.lengths = np.zeros(n, dtype=np.int64)

    def new(self, i: int, label: np.ndarray) -> None:
        true = self.codec.names(label)
        for _ in range(self.resamples + 1):
            f = progress(self.sampler.sample(self.rng), true)
            if f not in (TRUE, FALSE):
                break
        self.formulas[i] = f
        self.lengths[i] = 0


@dataclass
class _Returns:
    """Returns and lengths of the episodes that ended since the last row."""

    return_sum: float = 0.0
    length_sum: int = 0


class PpoOnTasks:
    """The engine method of `train_ltl2action` (see the module docstring)."""

    log_names = (METRICS_NAME,)

    def __init__(self, env: VectorEnv[Any, Any, Any], config: LTL2ActionConfig, *, propositions: Sequence[str], seed: int,
                 run_name: str, evaluator: Evaluator | None, device: str) -> None:  # fmt: skip
        ppo = config.ppo
        if env.num_envs != ppo.num_envs:
            raise ValueError(f"env has {env.num_envs} sub-envs but ppo.num_envs is {ppo.num_envs}")
        if env.metadata.get("autoreset_mode") is not AutoresetMode.DISABLED:
            raise ValueError("LTL2Action's training needs a vector env with autoreset disabled")
        self.env, self.config, self.ppo, self.seed = env, config, ppo, seed
        self.props = tuple(propositions)
        self.codec = LabelCodec(self.props)
        obs_space, act_space = env.single_observation_space, env.single_action_space
        self.discrete = isinstance(act_space, gym.spaces.Discrete)
        self.obs_dim = int(np.prod(obs_space.shape))
        self.action_dim = int(act_space.n) if self.discrete else int(np.prod(act_space.shape))
        self.low, self.high = (None, None) if self.discrete else (act_space.low, act_space.high)
        self.agent = LTL2ActionAgent(self.obs_dim, self.props, action_dim=self.action_dim, discrete=self.discrete, config=ppo, device=device)
        self.sampler = UntilSampler.from_name(config.sampler, self.props)
        # PPO draws its minibatches from a per-chunk generator; this one only carries the global
        # RNG states (Python, NumPy, torch) through checkpoints.
        self.rng = np.random.default_rng()
        self.losses = LossMeter(self.agent.loss_names)
        self.updates = 0
        self.episodes, self.returns, self.throughput = Outcomes(), _Returns(), Throughput()
        self.run_name, self.evaluator = run_name, evaluator

    @property
    def rollout_size(self) -> int:
        return self.ppo.rollout_size

    def bind(self, logs: CsvLogs) -> None:
        self.logs = logs

    def begin_chunk(self, chunk: int, step: int) -> None:
        n = self.ppo.num_envs
        chunk_seed = int(np.random.SeedSequence([self.seed, chunk]).generate_state(1)[0])
        self.task_rng, self.batch_rng = random.Random(chunk_seed), np.random.default_rng([self.seed, chunk, 1])
        obs, info = self.env.reset(seed=[self.task_rng.randrange(2**31) for _ in range(n)])
        self.obs = np.array(obs, dtype=np.float32).reshape(n, self.obs_dim)
        self.tasks = _Tasks(self.sampler, self.task_rng, self.codec, self.config.max_task_resamples, n)
        labels = self.codec.matrix(info["label"], n)
        for i in range(n):
            self.tasks.new(i, labels[i])
        self.returns_so_far = np.zeros(n)

    def collect(self, step: int) -> int:
        """One rollout of frames_per_proc steps per sub-env, then its PPO update."""
        tick = time.perf_counter()
        n, t_max, obs_dim, tasks = self.ppo.num_envs, self.ppo.frames_per_proc, self.obs_dim, self.tasks
        buf_obs = np.zeros((t_max, n, obs_dim), dtype=np.float32)
        buf_actions: list[np.ndarray] = []
        buf_logp = np.zeros((t_max, n), dtype=np.float32)
        buf_values = np.zeros((t_max, n), dtype=np.float32)
        buf_rewards = np.zeros((t_max, n), dtype=np.float32)
        buf_dones = np.zeros((t_max, n), dtype=bool)
        buf_formulas: list[Formula] = []
        obs = self.obs
        for t in range(t_max):
            actions, logp, values = self.agent.act(obs, tasks.formulas, deterministic=False)
            buf_obs[t], buf_logp[t], buf_values[t] = obs, logp, values
            buf_actions.append(actions)
            buf_formulas.extend(tasks.formulas)
            env_actions = actions if self.discrete else np.clip(actions, self.low, self.high)
            next_obs, _, terminated, truncated, info = self.env.step(env_actions)
            next_obs = np.array(next_obs, dtype=np.float32).reshape(n, obs_dim)
            labels = self.codec.matrix(info["label"], n)
            ended = np.zeros(n, dtype=bool)
            for i in range(n):
                f = progress(tasks.formulas[i], self.codec.names(labels[i]))
                reward = 1.0 if f == TRUE else -1.0 if f == FALSE else 0.0
                buf_rewards[t, i] = reward
                tasks.formulas[i] = f
                tasks.lengths[i] += 1
                self.returns_so_far[i] += reward
                ended[i] = reward != 0.0 or bool(terminated[i]) or bool(truncated[i])
                if ended[i]:
                    self.episodes.add(success=reward > 0, violation=reward < 0)
                    self.returns.return_sum += self.returns_so_far[i]
                    self.returns.length_sum += int(tasks.lengths[i])
                    self.returns_so_far[i] = 0.0
            buf_dones[t] = ended
            if ended.any():
                seeds = [self.task_rng.randrange(2**31) if e else None for e in ended]
                reset_obs, reset_info = self.env.reset(seed=seeds, options={"reset_mask": ended.copy()})
                reset_obs = np.asarray(reset_obs, dtype=np.float32).reshape(n, obs_dim)
                reset_labels = self.codec.matrix(reset_info["label"], n)
                for i in np.flatnonzero(ended):
                    next_obs[i] = reset_obs[i]
                    tasks.new(int(i), reset_labels[i])
            obs = next_obs
        self.obs = obs

        # --- advantages and the PPO update ---
        last_value = torch.as_tensor(self.agent.value(obs, tasks.formulas))
        adv, ret = gae(torch.as_tensor(buf_rewards), torch.as_tensor(buf_values), torch.as_tensor(buf_dones), last_value,
                       self.ppo.gamma, self.ppo.gae_lambda)  # fmt: skip
        dev, size = self.agent.device, t_max * n
        rollout = Rollout(
            obs=torch.as_tensor(buf_obs.reshape(-1, obs_dim), device=dev),
            formulas=tuple(buf_formulas),
            actions=torch.as_tensor(np.stack(buf_actions).reshape(size, *(() if self.discrete else (self.action_dim,))), device=dev),
            log_probs=torch.as_tensor(buf_logp.reshape(-1), device=dev),
            values=torch.as_tensor(buf_values.reshape(-1), device=dev),
            advantages=adv.reshape(-1).to(dev),
            returns=ret.reshape(-1).to(dev),
        )
        self.losses.add(self.agent.update(rollout, self.batch_rng))
        self.updates += 1
        self.throughput.add(time.perf_counter() - tick)
        return size

    def learn(self, step: int, collected: int) -> None:
        pass  # on-policy: the update is part of the rollout's collection

    def report(self, step: int, *, log: bool, evaluate: bool) -> None:
        if log:
            eps, returns = self.episodes.ended, self.returns
            row: dict[str, float] = {"step": step, "updates": self.updates, "train/episodes": eps}
            row["train/success_rate"] = self.episodes.success_rate()
            row["train/violation_rate"] = self.episodes.violation_rate()
            row["train/mean_return"] = returns.return_sum / eps if eps else float("nan")
            row["train/mean_length"] = returns.length_sum / eps if eps else float("nan")
            row.update(self.losses.means())
            row["time/train_s"] = self.throughput.elapsed_s
            row["time/train_steps_per_s"] = self.throughput.steps_per_s(step)
            self.logs.append(METRICS_NAME, row)
            self.episodes, self.returns = Outcomes(), _Returns()
            self.losses.reset()
            self.throughput.row_written(step)
        if evaluate and self.evaluator is not None:
            self.evaluator(step, LTL2ActionTaskPolicy(self.agent, self.props, env_step=step, seed=self.seed, run=self.run_name))

    def end_chunk(self, step: int) -> None:
        pass

    def finish(self, step: int) -> None:
        pass

    def status(self) -> Mapping[str, Any]:
        return {"updates": self.updates}

    def state_dict(self) -> dict[str, Any]:
        return {
            "agent": self.agent.state_dict(),
            "meta": agent_metadata(self.agent, self.obs_dim, self.action_dim, self.discrete),
            "ppo_config": asdict(self.ppo),
            "config": {"sampler": self.config.sampler},
            "seed": self.seed,
            "method": {
                "updates": self.updates, "episodes": asdict(self.episodes), "returns": asdict(self.returns),
                "throughput": asdict(self.throughput), "losses": self.losses.state_dict(),
            },  # fmt: skip
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.agent.load_state_dict(state["agent"])
        method = state["method"]
        self.updates = int(method["updates"])
        self.episodes, self.returns = Outcomes(**method["episodes"]), _Returns(**method["returns"])
        self.throughput = Throughput(**method["throughput"])
        self.losses.load_state_dict(method["losses"])

    def on_checkpoint(self, run_dir: Path, step: int) -> None:
        pass


def train_ltl2action(
    env: VectorEnv[Any, Any, Any],
    config: LTL2ActionConfig,
    *,
    propositions: Sequence[str],
    total_steps: int,
    seed: int,
    run_dir: str | Path,
    checkpoint_every: int = 50_000,
    eval_every: int = 50_000,
    evaluator: Evaluator | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    device: str = "cpu",
) -> RunOutcome:
    """Train LTL2Action on `env` (autoreset disabled); see the module docstring."""
    configure_torch(config.num_threads)
    seed_everything(seed)
    method = PpoOnTasks(env, config, propositions=propositions, seed=seed, run_name=Path(run_dir).name, evaluator=evaluator, device=device)
    size = method.rollout_size
    cadence = Cadence(total_steps=total_steps, checkpoint_every=-(-checkpoint_every // size) * size, log_every=size, eval_every=eval_every)
    return run(method, cadence, run_dir=run_dir, resume=resume, progress=progress, map_location=method.agent.device)
