"""What the explorer reads from the low-level learner: state features and goal values.

- `goal_values(agent, obs, goals)`: V(s, g) of the goal-conditioned critic, clipped to [0, 1]:
  SAC: min(Q1, Q2)(s, g, π_mean(s, g)); DQN: max_a Q(s, g, a). This is V_seek for an arbitrary
  conjunctive edge goal (R of §3.1 is 1 on success and terminal, so Q is a discounted success
  probability, minus violations).
- `critic_features(agent, obs)`: the critic's penultimate activations with the goal and action
  inputs set to zero — the frozen state features ψ(s) that LSPI is fitted on.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

from ltlx.agents.dqn import DQNAgent
from ltlx.agents.sac import SACAgent

_CHUNK = 4096


def _chunks(n: int) -> list[slice]:
    return [slice(i, min(i + _CHUNK, n)) for i in range(0, n, _CHUNK)]


@torch.no_grad()
def goal_values(agent: Any, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """V(s_i, g_i) for row-aligned observations (n, ...) and multi-hot goals (n, dim), in [0, 1]."""
    out = np.zeros(len(obs), dtype=np.float64)
    for part in _chunks(len(obs)):
        o = torch.as_tensor(obs[part], device=agent.device)
        g = torch.as_tensor(goals[part], dtype=torch.float32, device=agent.device)
        if isinstance(agent, SACAgent):
            o = o.float()
            action, _ = agent.actor(o, g, deterministic=True)
            q1, q2 = agent.critic(o, g, action)
            v = torch.minimum(q1, q2)
        elif isinstance(agent, DQNAgent):
            v = agent.q_net(o, g).max(dim=-1).values
        else:
            raise TypeError(f"no goal values for {type(agent).__name__}")
        out[part] = v.clamp(0.0, 1.0).cpu().numpy()
    return out


class _CriticBody(nn.Module):
    """The critic up to its penultimate layer, with the goal (and action) inputs fixed at zero."""

    def __init__(self, agent: Any) -> None:
        super().__init__()
        if isinstance(agent, SACAgent):
            self.encoder: nn.Module = copy.deepcopy(agent.critic.encoder)
            self.body = copy.deepcopy(agent.critic.q1[:-1])
        elif isinstance(agent, DQNAgent):
            self.encoder = copy.deepcopy(agent.q_net.encoder)
            self.body = copy.deepcopy(agent.q_net.head[:-1])
        else:
            raise TypeError(f"no critic features for {type(agent).__name__}")
        self.requires_grad_(False)

    def embed(self, obs: torch.Tensor) -> torch.Tensor:
        """The encoder's output: it does not depend on the goal, so a fit over many goals embeds once."""
        return self.encoder(obs if obs.dtype == torch.uint8 else obs.float()).float()

    def forward(self, obs: torch.Tensor, goal: torch.Tensor | None = None) -> torch.Tensor:
        return self.head(self.embed(obs), goal)

    def head(self, z: torch.Tensor, goal: torch.Tensor | None = None) -> torch.Tensor:
        parts = [z] if goal is None else [z, goal.float().expand(len(z), -1)]
        filled = sum(p.shape[1] for p in parts)
        zeros = self.body[0].in_features - filled  # the remaining goal (and action) slots of the input
        return self.body(torch.cat([*parts, z.new_zeros(len(z), zeros)], dim=-1))


class FrozenFeatures:
    """ψ(s) for LSPI, frozen when built: the critic's penultimate activations with the goal input
    set to the GVF's own goal (`kind="critic-goal"`) or to zero (`"critic"`), the action input zero;
    or the flattened observation (`"observation"`)."""

    def __init__(self, agent: Any, kind: str = "critic-goal") -> None:
        if kind not in ("critic-goal", "critic", "observation"):
            raise ValueError(f"unknown feature kind {kind!r}")
        self.kind = kind
        self.device = agent.device
        self.module = _CriticBody(agent).to(agent.device) if kind != "observation" else None

    def __call__(self, obs: np.ndarray, goal: np.ndarray | None = None) -> np.ndarray:
        """(n, h) features; `goal` (dim,) is the GVF's goal vector (used by critic-goal only)."""
        return self.from_embedding(self.embed(obs), goal)

    @torch.no_grad()
    def embed(self, obs: np.ndarray) -> np.ndarray:
        """The goal-independent part of ψ: the critic's encoder output (the flattened observation
        for kind "observation"). A CNN encoder is most of ψ's cost, so LSPI embeds each state once
        and then takes `from_embedding` for every goal."""
        if self.module is None:
            return np.asarray(obs, dtype=np.float64).reshape(len(obs), -1)
        rows = [self.module.embed(torch.as_tensor(obs[part], device=self.device)).cpu().numpy() for part in _chunks(len(obs))]
        return np.concatenate(rows)

    @torch.no_grad()
    def from_embedding(self, z: np.ndarray, goal: np.ndarray | None = None) -> np.ndarray:
        """ψ from `embed(obs)`: the same numbers as `self(obs, goal)`."""
        if self.module is None:
            return z
        g = None
        if self.kind == "critic-goal" and goal is not None:
            g = torch.as_tensor(np.asarray(goal, dtype=np.float32)[None], device=self.device)
        rows = [self.module.head(torch.as_tensor(z[part], device=self.device), g).cpu().numpy() for part in _chunks(len(z))]
        return np.concatenate(rows).astype(np.float64)

    def state_dict(self) -> dict[str, Any]:
        return {} if self.module is None else self.module.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if self.module is not None:
            self.module.load_state_dict(state)
