"""GCRL-LTL's training: one goal-conditioned policy for reaching each proposition, without LTL.

Goals are reach(p) (one-hot over the env's propositions), drawn uniformly among the
propositions false at the goal's start (GCRL-LTL cycles J → W → R → Y over episodes; uniform
draws give the same marginal). The learner is ltlx's shared goal-conditioned SAC, configured by
the experiment's `agent:` section like every learner, and trained by the low-level method
(`ltlx.train.lowlevel.GoalPractice`) on the run engine; GCRL-LTL's own training has no hindsight
relabelling, so its experiments set `agent.replay.relabel_ratio: 0`. The LTL part only happens at
test time (`ltlx.baselines.gcrl.policy`).
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv

from ltlx.agents.build import LearnerMismatch, check_distance_inputs
from ltlx.agents.goal_samplers import SingleEdgeGoalSampler
from ltlx.agents.sac import make_sac
from ltlx.baselines.gcrl.config import GCRLConfig
from ltlx.baselines.gcrl.policy import META_NAME, GCRLTaskPolicy, ValueCritic, reach_layout, write_metadata
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.schema import AgentConfig
from ltlx.files import write_text_atomic
from ltlx.taskgraph.goals import goal_reward
from ltlx.train.engine import ProgressFn
from ltlx.train.lowlevel import LowLevelConfig, RunResult, as_vector_env, train_lowlevel
from ltlx.train.seeding import seed_everything


def train_gcrl(
    env: gym.Env[Any, Any] | VectorEnv[Any, Any, Any],
    config: GCRLConfig,
    learner: AgentConfig,
    *,
    propositions: Sequence[str],
    total_steps: int,
    seed: int,
    run_dir: str | Path,
    checkpoint_every: int = 50_000,
    eval_env: gym.Env[Any, Any] | VectorEnv[Any, Any, Any] | None = None,
    eval_every: int = 50_000,
    resume: bool = False,
    progress: ProgressFn | None = None,
    device: str = "cpu",
    input_scale: Callable[[int], Sequence[float] | None] | None = None,
    distance_spans: Callable[[int], Sequence[float] | None] | None = None,
    task_hook: Callable[[int, GCRLTaskPolicy], None] | None = None,
) -> RunResult:
    """Train GCRL-LTL's reach(p) policy on a continuous-action env (next-step or same-step autoreset).

    `input_scale(obs_dim)` gives the networks' observation scale (`EnvInfo.observation_scale`),
    `distance_spans(obs_dim)` the distance-coded inputs (`EnvInfo.distance_spans`, used with
    `agent.sac.distance_inputs`).
    `task_hook(env_step, policy)` gets the test-time LTL policy over the live networks at every
    evaluation point (the learning curve on an LTL suite, as the explorer's)."""
    venv = as_vector_env(env)
    space = venv.single_action_space
    if not isinstance(space, gym.spaces.Box):
        raise ValueError("GCRL-LTL in ltlx needs continuous (Box) actions: the avoidance rule blends continuous actions")
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    layout = reach_layout(propositions)
    obs_shape = venv.single_observation_space.shape
    assert obs_shape is not None
    obs_dim, action_dim = int(np.prod(obs_shape)), int(np.prod(space.shape))
    meta = write_metadata(run_dir, obs_dim=obs_dim, action_low=space.low, action_high=space.high, propositions=layout.propositions,
                          config=config, sac=learner.sac, seed=seed)  # fmt: skip
    write_text_atomic(run_dir / META_NAME, json.dumps(meta, indent=2) + "\n")

    seed_everything(seed)
    obs_scale = None if input_scale is None else input_scale(obs_dim)
    spans = None if distance_spans is None else distance_spans(obs_dim)
    check_distance_inputs(learner.sac, spans, "this env")
    if learner.sac.action_range != "full":
        # Its saved policy (policy.json and the weights) is rebuilt with the full range.
        raise LearnerMismatch(f"agent.sac.action_range {learner.sac.action_range!r}: GCRL-LTL's reach policies act over the full range; use full")
    if learner.sac.goal_inputs != "flat":
        # GCRL-LTL's reach(p) primitives are one goal each, and its saved policy is rebuilt flat.
        raise LearnerMismatch(f"agent.sac.goal_inputs {learner.sac.goal_inputs!r}: GCRL-LTL's reach policies read the goal flat; use flat")
    if learner.sac.next_goal_share > 0:
        # Its Büchi loops pursue one reach(p) at a time, with nothing that says which comes next.
        raise LearnerMismatch("agent.sac.next_goal_share: GCRL-LTL's reach policies read one goal; use 0")
    agent = make_sac(obs_dim, layout.dim, action_dim, learner.sac, device=device, obs_scale=obs_scale, distance_spans=spans)
    buffer = SegmentReplayBuffer(
        obs_shape=(obs_dim,), obs_dtype=np.float32, action_shape=(action_dim,), action_dtype=np.float32,
        layout=layout, reward_fn=functools.partial(goal_reward, layout=layout), config=learner.replay, gamma=learner.sac.gamma,
    )  # fmt: skip
    low = LowLevelConfig(
        total_steps=total_steps, seed=seed, learner=learner, goal_timeout=config.goal_timeout, eval_every=eval_every,
        eval_episodes=config.eval_episodes, checkpoint_every=checkpoint_every,
    )  # fmt: skip

    def on_evaluate(env_step: int, _agent: object) -> None:
        assert task_hook is not None
        critic = ValueCritic(agent, layout, action_dim)
        policy = GCRLTaskPolicy(critic, config, action_low=space.low, action_high=space.high, env_step=env_step, seed=seed, run=run_dir.name)
        task_hook(env_step, policy)

    return train_lowlevel(
        venv, agent, buffer, SingleEdgeGoalSampler(layout), low, run_dir=run_dir, eval_env=eval_env, resume=resume,
        progress=progress, on_evaluate=None if task_hook is None else on_evaluate,
    )  # fmt: skip
