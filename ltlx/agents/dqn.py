"""Goal-conditioned Double DQN for discrete actions (MiniGrid): pure losses and one explicit update step.

R of §3.1 is in {-1, 0, 1} and ends the goal when non-zero, so every return lies in [-1, 1]; the
target is clipped to `value_bounds` to keep early bootstrapping from drifting outside it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from ltlx.agents.networks import CNNEncoder, FlatEncoder, GoalQNetwork
from ltlx.buffers.replay import Batch


@dataclass(frozen=True, kw_only=True, slots=True)
class DQNConfig:
    gamma: float = 0.98
    """Discount per env step."""
    lr: float = 5e-4
    """Adam learning rate."""
    tau: float = 1.0
    """Target update factor: 1.0 copies the online net every `target_update_interval` updates."""
    target_update_interval: int = 250
    """Gradient updates between target-network updates."""
    eps_start: float = 1.0
    eps_end: float = 0.05
    eps_decay_steps: int = 10_000
    """Env steps over which ε decays linearly from eps_start to eps_end."""
    max_grad_norm: float = 10.0
    value_bounds: tuple[float, float] = (-1.0, 1.0)
    """Range of the TD target; R ∈ {-1, 0, 1} with termination bounds every return to [-1, 1]."""
    hidden: tuple[int, ...] = (256, 256)
    """Hidden widths of the Q head (after the observation encoder)."""
    encoder: str = "flat"
    """Observation encoder: "flat" (symbolic vectors) or "cnn" (uint8 RGB images, H × W × 3)."""

    def __post_init__(self) -> None:
        if self.encoder not in ("flat", "cnn"):
            raise ValueError(f"encoder must be 'flat' or 'cnn', got {self.encoder!r}")
        if not 0.0 < self.gamma <= 1.0 or not 0.0 < self.tau <= 1.0:
            raise ValueError(f"need 0 < gamma <= 1 and 0 < tau <= 1, got {self.gamma}, {self.tau}")
        if self.eps_decay_steps <= 0 or self.target_update_interval <= 0:
            raise ValueError("eps_decay_steps and target_update_interval must be positive")


# ---- algorithm: pure functions ---------------------------------------------------------------------


def epsilon_at(step: int, config: DQNConfig) -> float:
    """Linear ε schedule over env steps."""
    frac = min(step / config.eps_decay_steps, 1.0)
    return config.eps_start + frac * (config.eps_end - config.eps_start)


def double_q_target(
    reward: torch.Tensor,
    terminal: torch.Tensor,
    next_q_online: torch.Tensor,
    next_q_target: torch.Tensor,
    gamma: float | torch.Tensor,
    bounds: tuple[float, float],
) -> torch.Tensor:
    """r + γ (1 − terminal) Q_target(s', argmax_a Q_online(s', a)), clipped to `bounds` (γ may be per-row γ^steps)."""
    best = next_q_online.argmax(dim=-1, keepdim=True)
    next_value = next_q_target.gather(-1, best).squeeze(-1)
    return (reward + gamma * (~terminal).float() * next_value).clamp(*bounds)


def td_loss(q_taken: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    return nn.functional.smooth_l1_loss(q_taken, target)


# ---- plumbing: the agent's components and its update step -----------------------------------------


@dataclass(kw_only=True)
class DQNAgent:
    """Double DQN assembled from its components; build one with `make_dqn`."""

    q_net: GoalQNetwork
    q_target: GoalQNetwork
    optimizer: torch.optim.Optimizer
    config: DQNConfig
    num_actions: int
    device: torch.device
    num_updates: int = 0
    loss_names: ClassVar[tuple[str, ...]] = ("losses/td", "losses/q_mean")

    @torch.no_grad()
    def act(self, obs: np.ndarray, goal: np.ndarray, *, explore: bool, step: int) -> np.ndarray:
        """ε-greedy actions (ε from the schedule at env step `step`) or greedy ones."""
        o = torch.as_tensor(obs, device=self.device)
        g = torch.as_tensor(goal, dtype=torch.float32, device=self.device)
        greedy = self.q_net(o, g).argmax(dim=-1)
        if explore:
            # torch's RNG, so seeding and checkpoints cover exploration noise in one place
            n = greedy.shape[0]
            random_actions = torch.randint(self.num_actions, (n,), device=self.device)
            explore_mask = torch.rand(n, device=self.device) < epsilon_at(step, self.config)
            greedy = torch.where(explore_mask, random_actions, greedy)
        return greedy.cpu().numpy()

    def update(self, batch: Batch[torch.Tensor]) -> dict[str, float]:
        """One gradient step on the TD loss, then the target-network update when due."""
        cfg = self.config
        with torch.no_grad():
            target = double_q_target(
                batch.reward,
                batch.terminal,
                self.q_net(batch.next_obs, batch.goal),
                self.q_target(batch.next_obs, batch.goal),
                cfg.gamma ** batch.steps.float(),
                cfg.value_bounds,
            )
        q_taken = self.q_net(batch.obs, batch.goal).gather(-1, batch.action.long().view(-1, 1)).squeeze(-1)
        loss = td_loss(q_taken, target)
        self.optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(self.q_net.parameters(), cfg.max_grad_norm)
        self.optimizer.step()

        self.num_updates += 1
        if self.num_updates % cfg.target_update_interval == 0:
            with torch.no_grad():
                for t, s in zip(self.q_target.parameters(), self.q_net.parameters(), strict=True):
                    t.lerp_(s, cfg.tau)
        return {"losses/td": loss.item(), "losses/q_mean": q_taken.mean().item()}

    def state_dict(self) -> dict[str, Any]:
        return {
            "q_net": self.q_net.state_dict(),
            "q_target": self.q_target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "num_updates": self.num_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.q_net.load_state_dict(state["q_net"])
        self.q_target.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.num_updates = int(state["num_updates"])


def make_dqn(
    obs_shape: tuple[int, ...], goal_dim: int, num_actions: int, config: DQNConfig, device: torch.device | str = "cpu"
) -> DQNAgent:
    """Build the Q-network (MLP or CNN encoder per `config.encoder`), its target and optimiser."""
    dev = torch.device(device)
    encoder: nn.Module = CNNEncoder(obs_shape) if config.encoder == "cnn" else FlatEncoder(obs_shape)
    q_net = GoalQNetwork(encoder, goal_dim, num_actions, config.hidden).to(dev)
    q_target = copy.deepcopy(q_net).requires_grad_(False)
    return DQNAgent(
        q_net=q_net,
        q_target=q_target,
        optimizer=torch.optim.Adam(q_net.parameters(), lr=config.lr),
        config=config,
        num_actions=num_actions,
        device=dev,
    )
