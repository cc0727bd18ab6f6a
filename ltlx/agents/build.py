"""Where learners come from: `make_learner` builds a fresh one for an env's spaces as the `agent:`
settings say; `build_learner(learner.spec(), device)` rebuilds a saved one from its spec (fresh
weights; load them with `load_state_dict`; the spec's format is in `ltlx.agents.spec`). Adding a
learner means adding it here, beside its module and its settings in `ltlx.agents.config`."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import torch

from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.networks import categories_of
from ltlx.agents.protocol import Learner
from ltlx.agents.sac import make_sac
from ltlx.agents.spec import fields_with_tuples


def build_learner(spec: dict[str, Any], device: str | torch.device = "cpu") -> Learner:
    """A freshly initialised learner of the kind and sizes `spec` describes."""
    obs_shape = tuple(int(x) for x in spec["obs_shape"])
    goal_dim = int(spec["goal_dim"])
    blocks = [(int(a), int(b)) for a, b in spec["proposition_inputs"]] if "proposition_inputs" in spec else None
    if spec["algo"] == "sac":
        sac = SACConfig(**fields_with_tuples(spec["config"]))
        return make_sac(math.prod(obs_shape), goal_dim, int(spec["action_dim"]), sac, device=device, action_spans=spec.get("action_scale"),
                        proposition_inputs=blocks)  # fmt: skip
    if spec["algo"] == "dqn":
        dqn = DQNConfig(**fields_with_tuples(spec["config"]))
        categories = tuple(int(c) for c in spec["categories"]) if "categories" in spec else None
        return make_dqn(obs_shape, goal_dim, int(spec["num_actions"]), dqn, device=device, categories=categories,
                        proposition_inputs=blocks)  # fmt: skip
    raise ValueError(f"unknown learner {spec['algo']!r} (known: sac, dqn)")


class LearnerMismatch(ValueError):
    """The settings ask for a learner that cannot act in the env (e.g. SAC on discrete actions)."""


def resolve_algo(algo: str, action_space: gym.Space[Any]) -> str:
    """`auto` picks SAC for continuous (Box) actions and Double DQN for discrete ones."""
    if algo != "auto":
        return algo
    return "sac" if isinstance(action_space, gym.spaces.Box) else "dqn"


def check_distance_inputs(sac: SACConfig, distance_spans: Any, env_name: str = "the env") -> None:
    """LearnerMismatch if `sac` asks for a distance coding (`SACConfig.distance_inputs`) and the env
    marks no distance-coded inputs (`distance_spans` None): the option would silently do nothing."""
    if sac.distance_inputs != "raw" and distance_spans is None:
        raise LearnerMismatch(f"agent.sac.distance_inputs {sac.distance_inputs!r}: {env_name} has no distance-coded inputs; use raw")


def make_learner(
    algo: str, observation_space: gym.Space[Any], action_space: gym.Space[Any], goal_dim: int, *, sac: SACConfig, dqn: DQNConfig,
    device: str | torch.device = "cpu", obs_scale: Any = None, distance_spans: Any = None, env_name: str = "the env",
    reach_mask: Any = None, action_spans: Any = None, proposition_inputs: Any = None,
) -> Learner:
    """A fresh goal-conditioned learner for an env's spaces (`obs_scale`, `distance_spans`,
    `action_spans`, `proposition_inputs`: SAC's per-feature input scale, distance-coded inputs,
    actuator ranges and per-proposition sensor blocks, `EnvInfo`; `reach_mask`: the goal vector's
    reach entries, `GoalLayout.reach_mask`)."""
    algo = resolve_algo(algo, action_space)
    obs_shape = tuple(observation_space.shape or ())
    if algo == "sac":
        if not isinstance(action_space, gym.spaces.Box):
            raise LearnerMismatch(f"agent.algo sac needs a Box action space; {env_name} has {action_space}")
        check_distance_inputs(sac, distance_spans, env_name)
        if sac.action_range == "responsive" and not action_spans:
            raise LearnerMismatch(f"agent.sac.action_range 'responsive': {env_name} names no actuator ranges; use full")
        if sac.goal_inputs == "propositions" and not proposition_inputs:
            raise LearnerMismatch(f"agent.sac.goal_inputs 'propositions': {env_name} names no sensor block per proposition; use flat")
        return make_sac(
            math.prod(obs_shape), goal_dim, math.prod(action_space.shape), sac, device=device, obs_scale=obs_scale,
            distance_spans=distance_spans, action_spans=action_spans, proposition_inputs=proposition_inputs,
        )  # fmt: skip
    if algo == "dqn":
        if not isinstance(action_space, gym.spaces.Discrete):
            raise LearnerMismatch(f"agent.algo dqn needs a Discrete action space; {env_name} has {action_space}")
        if dqn.encoder == "cnn" and len(obs_shape) != 3:
            raise LearnerMismatch(f"agent.dqn.encoder 'cnn' needs H × W × C observations, got shape {obs_shape}; use flat")
        categories = None
        if dqn.encoder == "onehot":
            try:
                categories = categories_of(getattr(observation_space, "high", None))
            except ValueError as err:
                raise LearnerMismatch(f"agent.dqn.encoder 'onehot': {env_name}'s observations do not fit ({err}); use flat") from None
        if dqn.goal_inputs == "propositions" and not proposition_inputs:
            raise LearnerMismatch(f"agent.dqn.goal_inputs 'propositions': {env_name}'s observation has no block per proposition; use flat")
        if dqn.clock_by_reach and reach_mask is None:
            raise LearnerMismatch("agent.dqn.eps_goal_clock 'reach' needs a goal layout; this learner has none")
        return make_dqn(obs_shape, goal_dim, int(action_space.n), dqn, device=device, categories=categories, reach_mask=reach_mask,
                        proposition_inputs=proposition_inputs)  # fmt: skip
    raise LearnerMismatch(f"unknown learner {algo!r} (known: auto, sac, dqn)")
