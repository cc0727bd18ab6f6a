"""What the explorer reads from the low-level learner: state features and goal values.

- `goal_values(agent, obs, goals)`: the learner's V(s, g) (`Learner.value`) clipped to [0, 1].
  This is V_seek for an arbitrary conjunctive edge goal (R of §3.1 is 1 on success and terminal,
  so Q is a discounted success probability, minus violations).
- `FrozenFeatures(agent, kind)`: the critic's penultimate activations (`Learner.frozen_features`)
  — the frozen state features ψ(s) that LSPI is fitted on.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from ltlx.agents.protocol import Learner

_CHUNK = 4096


def _chunks(n: int) -> list[slice]:
    return [slice(i, min(i + _CHUNK, n)) for i in range(0, n, _CHUNK)]


def goal_values(agent: Learner, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """V(s_i, g_i) for row-aligned observations (n, ...) and multi-hot goals (n, dim), in [0, 1]."""
    out = np.zeros(len(obs), dtype=np.float64)
    for part in _chunks(len(obs)):
        out[part] = np.clip(agent.value(obs[part], goals[part]), 0.0, 1.0)
    return out


class FrozenFeatures:
    """ψ(s) for LSPI, frozen when built: the critic's penultimate activations with the goal input
    set to the GVF's own goal (`kind="critic-goal"`) or to zero (`"critic"`), the action input zero;
    or the flattened observation (`"observation"`)."""

    def __init__(self, agent: Learner, kind: str = "critic-goal") -> None:
        if kind not in ("critic-goal", "critic", "observation"):
            raise ValueError(f"unknown feature kind {kind!r}")
        self.kind = kind
        self.device = agent.device
        self.module = agent.frozen_features() if kind != "observation" else None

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
