"""Builds small real training runs on the toy envs, shared by the train tests (and run as a script for kill tests).

`python3 tests/train/toy_runs.py RUN_DIR ALGO TOTAL [--resume] [--kill-at STEP]` trains and, with
--kill-at, SIGKILLs itself at the first progress call at or after STEP.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import signal
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import ltlx.envs.registry  # noqa: F401  (registers the toy ids)
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.goal_samplers import SingleEdgeGoalSampler
from ltlx.agents.sac import make_sac
from ltlx.buffers.config import ReplayConfig
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.schema import AgentConfig
from ltlx.taskgraph.goals import GoalLayout, GoalSpace, goal_reward
from ltlx.train.engine import ProgressFn
from ltlx.train.lowlevel import LowLevelConfig, RunResult, train_lowlevel
from ltlx.train.seeding import seed_everything

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.REACH_MAINTAIN_NEG)

DQN_TOY = DQNConfig(gamma=0.8, lr=1e-3, hidden=(128, 128), eps_decay_steps=4_000, target_update_interval=100)
SAC_TOY = SACConfig(gamma=0.9, actor_lr=1e-3, critic_lr=1e-3, hidden=(64, 64))
ZONES_RECIPE = "sac-zones-recipe"
"""SAC as ZoneEnv trains it: colored exploration noise, n-step returns, no entropy backup."""
DQN_GUARDED = "dqn-self-loop-guard"
"""DQN with the self-loop guard, whose per-sub-env memory the checkpoint must carry."""
DQN_LOOP_GUARDED = "dqn-loop-guard"
"""DQN with both guards: a resumed run starts its chunk with fresh loop-guard records, as the
uninterrupted run does."""


def toy_vec(algo: str, num_envs: int, mode: AutoresetMode = AutoresetMode.NEXT_STEP, **kwargs: object) -> gym.vector.VectorEnv:
    gym_id = "ltlx/Toy-v0" if algo.startswith("dqn") else "ltlx/ToyContinuous-v0"  # sac and the ZoneEnv recipe
    return gym.vector.SyncVectorEnv([lambda: gym.make(gym_id, **kwargs) for _ in range(num_envs)], autoreset_mode=mode)


def run_toy(
    run_dir: str | Path,
    algo: str,
    config: LowLevelConfig,
    *,
    resume: bool = False,
    progress: ProgressFn | None = None,
    num_envs: int = 4,
    mode: AutoresetMode = AutoresetMode.NEXT_STEP,
) -> tuple[RunResult, SegmentReplayBuffer]:
    seed_everything(config.seed)
    env, eval_env = toy_vec(algo, num_envs, mode), toy_vec(algo, num_envs)
    obs_shape = env.single_observation_space.shape
    assert obs_shape is not None
    recipe = algo == ZONES_RECIPE
    discrete = algo.startswith("dqn")
    if discrete:
        guards = {"self_loop_guard": algo in (DQN_GUARDED, DQN_LOOP_GUARDED), "loop_guard": algo == DQN_LOOP_GUARDED}
        agent = make_dqn(obs_shape, LAYOUT.dim, 4, dataclasses.replace(DQN_TOY, **guards))
    else:
        agent = make_sac(obs_shape[0], LAYOUT.dim, 2, dataclasses.replace(SAC_TOY, backup_entropy=not recipe))
    buffer = SegmentReplayBuffer(
        obs_shape=obs_shape,
        obs_dtype=np.float32,
        action_shape=() if discrete else (2,),
        action_dtype=np.int64 if discrete else np.float32,
        layout=LAYOUT,
        reward_fn=functools.partial(goal_reward, layout=LAYOUT),
        config=ReplayConfig(capacity=100_000, n_step=5 if recipe else 1),
        gamma=SAC_TOY.gamma,
    )
    result = train_lowlevel(
        env, agent, buffer, SingleEdgeGoalSampler(LAYOUT), config,
        run_dir=run_dir, eval_env=eval_env, resume=resume, progress=progress,
    )
    return result, buffer


def _main(argv: list[str]) -> None:
    run_dir, algo, total = argv[0], argv[1], int(argv[2])
    kill_at = int(argv[argv.index("--kill-at") + 1]) if "--kill-at" in argv else None

    def progress(step: int, status: object) -> None:
        if kill_at is not None and step >= kill_at:
            os.kill(os.getpid(), signal.SIGKILL)

    learner = AgentConfig(
        batch_size=32, learning_starts=100, updates_per_step=0.25, num_threads=1,
        action_noise_beta=1.0 if algo == ZONES_RECIPE else None, action_noise_length=64,
    )  # fmt: skip
    cfg = LowLevelConfig(total_steps=total, seed=3, learner=learner, eval_every=300, eval_episodes=8, checkpoint_every=400)
    run_toy(run_dir, algo, cfg, resume="--resume" in argv, progress=progress)


if __name__ == "__main__":
    _main(sys.argv[1:])
