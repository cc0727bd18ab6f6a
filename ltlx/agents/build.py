"""`build_learner(learner.spec(), device)`: a saved learner rebuilt from its spec (fresh weights;
load them with `load_state_dict`). The spec's format is in `ltlx.agents.spec`."""

from __future__ import annotations

import math
from typing import Any

import torch

from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.protocol import Learner
from ltlx.agents.sac import make_sac
from ltlx.agents.spec import fields_with_tuples


def build_learner(spec: dict[str, Any], device: str | torch.device = "cpu") -> Learner:
    """A freshly initialised learner of the kind and sizes `spec` describes."""
    obs_shape = tuple(int(x) for x in spec["obs_shape"])
    goal_dim = int(spec["goal_dim"])
    if spec["algo"] == "sac":
        sac = SACConfig(**fields_with_tuples(spec["config"]))
        return make_sac(math.prod(obs_shape), goal_dim, int(spec["action_dim"]), sac, device=device)
    if spec["algo"] == "dqn":
        dqn = DQNConfig(**fields_with_tuples(spec["config"]))
        return make_dqn(obs_shape, goal_dim, int(spec["num_actions"]), dqn, device=device)
    raise ValueError(f"unknown learner {spec['algo']!r} (known: sac, dqn)")
