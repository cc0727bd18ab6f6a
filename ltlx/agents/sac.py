"""Goal-conditioned SAC for continuous actions (ZoneEnv): pure losses and one explicit update step.

Rewards are R of §3.1 ∈ {-1, 0, 1}, paired with termination, so targets bootstrap only where
`terminal` is False (truncated transitions keep bootstrapping; the buffer decides `terminal`).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from ltlx.agents.config import SACConfig
from ltlx.agents.networks import FlatEncoder, FrozenCriticBody, PropositionRoles, SquashedGaussianActor, TwinQCritic, pair_goals
from ltlx.agents.optimizers import restore_optimizer
from ltlx.agents.spec import plain_fields
from ltlx.buffers.replay import Batch


# ---- algorithm: pure loss functions ----------------------------------------------------------------


def soft_td_target(
    reward: torch.Tensor,
    terminal: torch.Tensor,
    next_q1: torch.Tensor,
    next_q2: torch.Tensor,
    next_log_prob: torch.Tensor,
    alpha: torch.Tensor,
    gamma: float | torch.Tensor,
    backup_entropy: bool = True,
) -> torch.Tensor:
    """r + γ (1 − terminal) (min(Q1', Q2') − α log π(a' | s', g)); without the α term if not `backup_entropy`.

    `gamma` may be a per-row tensor γ^steps (n-step returns)."""
    next_value = torch.minimum(next_q1, next_q2)
    if backup_entropy:
        next_value = next_value - alpha * next_log_prob
    return reward + gamma * (~terminal).float() * next_value


def critic_loss(q1: torch.Tensor, q2: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    return 0.5 * (((q1 - target) ** 2).mean() + ((q2 - target) ** 2).mean())


def actor_loss(q1_pi: torch.Tensor, q2_pi: torch.Tensor, log_prob: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
    return (alpha * log_prob - torch.minimum(q1_pi, q2_pi)).mean()


def alpha_loss(log_alpha: torch.Tensor, log_prob: torch.Tensor, target_entropy: float) -> torch.Tensor:
    return -(log_alpha * (log_prob + target_entropy).detach()).mean()


def polyak_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    with torch.no_grad():
        torch._foreach_lerp_(list(target.parameters()), list(source.parameters()), tau)


# ---- plumbing: the agent's components and its update step -----------------------------------------


@dataclass(kw_only=True)
class SACAgent:
    """SAC assembled from its components; build one with `make_sac`."""

    actor: SquashedGaussianActor
    critic: TwinQCritic
    critic_target: TwinQCritic
    log_alpha: torch.Tensor
    actor_opt: torch.optim.Optimizer
    critic_opt: torch.optim.Optimizer
    alpha_opt: torch.optim.Optimizer | None
    config: SACConfig
    target_entropy: float
    device: torch.device
    num_updates: int = 0
    loss_names: ClassVar[tuple[str, ...]] = (
        "losses/critic", "losses/actor", "losses/alpha", "losses/q_mean", "losses/alpha_value",
    )

    @property
    def reads_next_goal(self) -> bool:
        """Whether the networks read the goal that follows as well (`SACConfig.next_goal_share`)."""
        return self.config.next_goal_share > 0

    def _goal_input(self, goal: Any, next_goal: Any = None) -> torch.Tensor:
        """The networks' goal input for goals (n, dim) and, if they read one, next goals (n, dim)
        (None or all-zero rows: none)."""
        g = torch.as_tensor(goal, dtype=torch.float32, device=self.device)
        if not self.reads_next_goal:
            if next_goal is not None:
                raise ValueError("this learner reads no next goal (agent.sac.next_goal_share is 0)")
            return g
        nxt = None if next_goal is None else torch.as_tensor(next_goal, dtype=torch.float32, device=self.device)
        return pair_goals(g, nxt, self.critic.roles.num_props if self.critic.roles is not None else 1)

    @torch.no_grad()
    def act(
        self, obs: np.ndarray, goal: np.ndarray, *, explore: bool, step: int, noise: np.ndarray | None = None,
        next_goal: np.ndarray | None = None,
    ) -> np.ndarray:  # fmt: skip
        """Actions for a batch of (obs, goal); `explore` samples, otherwise the mean action.

        `noise` (B, action_dim), when exploring, is the standard normal ε of the sample
        (a = tanh(μ + σ ε)); pass colored noise (`exploration_noise.ColoredNoise`) to correlate
        it in time. None draws white noise. `next_goal` (B, dim): the goal each row pursues
        after `goal`, for a learner that `reads_next_goal` (None: none).
        """
        o = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
        g = self._goal_input(goal, next_goal)
        eps = None if noise is None else torch.as_tensor(noise, dtype=torch.float32, device=self.device)
        action, _ = self.actor(o, g, deterministic=not explore, eps=eps)
        return action.cpu().numpy()

    @torch.no_grad()
    def _with_next_goals(self, batch: Batch[torch.Tensor], next_obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The minibatch's goals paired with its next goals (`Batch.next_goal`, drawn by the
        buffer; none given: none), and the rewards the pairs earn: where a row's own goal is
        achieved and a next goal follows, its R = 1 (discounted over an n-step window) becomes
        R · (1 − w + w · V(s', g')), w = `next_goal_weight`, with V from the target critic at the
        actor's mean action for g' alone. Violations keep R = −1."""
        goal, reward = batch.goal, batch.reward
        next_goal = batch.next_goal if batch.next_goal is not None else torch.zeros_like(goal)
        arrived = (next_goal != 0).any(dim=1) & batch.terminal & (reward > 0)
        if arrived.any():
            s, g = next_obs[arrived], self._goal_input(next_goal[arrived])
            a, _ = self.actor(s, g, deterministic=True)
            follow_on = torch.minimum(*self.critic_target(s, g, a)).clamp(-1.0, 1.0)
            w = self.config.next_goal_weight
            reward = reward.clone()
            reward[arrived] = reward[arrived] * (1.0 - w + w * follow_on)
        return self._goal_input(goal, next_goal), reward

    def forget(self, rows: np.ndarray) -> None:
        """SAC keeps nothing per sub-env between steps (exploration noise lives in the loop)."""

    def update(self, batch: Batch[torch.Tensor]) -> dict[str, float]:
        """One gradient step on critic, actor and α from a (relabelled) minibatch."""
        cfg = self.config
        obs, goal, next_obs, reward = batch.obs.float(), batch.goal, batch.next_obs.float(), batch.reward
        alpha = self.log_alpha.exp().detach()
        if self.reads_next_goal:
            goal, reward = self._with_next_goals(batch, next_obs)

        with torch.no_grad():
            next_action, next_logp = self.actor(next_obs, goal)
            nq1, nq2 = self.critic_target(next_obs, goal, next_action)
            target = soft_td_target(
                reward, batch.terminal, nq1, nq2, next_logp, alpha, cfg.gamma ** batch.steps.float(),
                backup_entropy=cfg.backup_entropy,
            )
        q1, q2 = self.critic(obs, goal, batch.action.float())
        loss_q = critic_loss(q1, q2, target)
        self.critic_opt.zero_grad()
        loss_q.backward()
        self.critic_opt.step()

        action, logp = self.actor(obs, goal)
        # The actor's loss differentiates through the critic, but the critic's weights need no
        # gradients here (a third of the backward pass saved on CPU).
        self.critic.requires_grad_(False)
        q1_pi, q2_pi = self.critic(obs, goal, action)
        self.critic.requires_grad_(True)
        loss_pi = actor_loss(q1_pi, q2_pi, logp, alpha)
        self.actor_opt.zero_grad()
        loss_pi.backward()
        self.actor_opt.step()

        loss_alpha = torch.zeros(())
        if self.alpha_opt is not None:
            loss_alpha = alpha_loss(self.log_alpha, logp, self.target_entropy)
            self.alpha_opt.zero_grad()
            loss_alpha.backward()
            self.alpha_opt.step()

        polyak_update(self.critic_target, self.critic, cfg.tau)
        self.num_updates += 1
        return {
            "losses/critic": loss_q.item(),
            "losses/actor": loss_pi.item(),
            "losses/alpha": loss_alpha.item(),
            "losses/q_mean": q1.mean().item(),
            "losses/alpha_value": alpha.item(),
        }

    @torch.no_grad()
    def value(self, obs: np.ndarray, goal: np.ndarray, next_goal: np.ndarray | None = None) -> np.ndarray:
        """V(s, g) = min(Q1, Q2)(s, g, π's mean action) per row (float32 (n,)); with `next_goal`
        (a learner that `reads_next_goal`), V(s, g, g')."""
        o = torch.as_tensor(obs, device=self.device).float()
        g = self._goal_input(goal, next_goal)
        action, _ = self.actor(o, g, deterministic=True)
        return torch.minimum(*self.critic(o, g, action)).cpu().numpy()

    @torch.no_grad()
    def action_value(self, obs: np.ndarray, goal: np.ndarray, action: np.ndarray, next_goal: np.ndarray | None = None) -> np.ndarray:
        """min(Q1, Q2)(s, g, a) per row (float32 (n,)); `next_goal` as for `value`."""
        o = torch.as_tensor(obs, device=self.device).float()
        g = self._goal_input(goal, next_goal)
        a = torch.as_tensor(action, dtype=torch.float32, device=self.device)
        return torch.minimum(*self.critic(o, g, a)).cpu().numpy()

    def frozen_features(self) -> FrozenCriticBody:
        """The first critic (Q1) without its output layer; its input's goal and action slots are
        the ones `FrozenCriticBody` fills with zeros (and the next goal, where it reads one)."""
        return FrozenCriticBody(self.critic.encoder, self.critic.q1[:-1], self.critic.roles, self.critic.goal_dim, paired=self.reads_next_goal)

    def spec(self) -> dict[str, Any]:
        obs_dim = int(self.critic.encoder.obs_dim)
        goal_dim = int(self.critic.goal_dim) // (2 if self.reads_next_goal else 1)
        spec = {"algo": "sac", "obs_shape": [obs_dim], "goal_dim": goal_dim,
                "action_dim": int(self.actor.mean.out_features), "config": plain_fields(self.config)}  # fmt: skip
        if self.actor.action_scale is not None:
            spec["action_scale"] = [float(s) for s in self.actor.action_scale.tolist()]
        if self.critic.roles is not None:
            spec["proposition_inputs"] = self.critic.roles.spans()
        return spec

    def state_dict(self) -> dict[str, Any]:
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "log_alpha": self.log_alpha.detach().clone(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "alpha_opt": None if self.alpha_opt is None else self.alpha_opt.state_dict(),
            "num_updates": self.num_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        restore_optimizer(self.actor_opt, state["actor_opt"])
        restore_optimizer(self.critic_opt, state["critic_opt"])
        if self.alpha_opt is not None:
            if state["alpha_opt"] is None:  # the checkpoint's run had a fixed α: nothing to resume it from
                raise KeyError("alpha_opt (the checkpoint was trained without autotune_alpha)")
            restore_optimizer(self.alpha_opt, state["alpha_opt"])
        self.num_updates = int(state["num_updates"])


def make_sac(
    obs_dim: int,
    goal_dim: int,
    action_dim: int,
    config: SACConfig,
    device: torch.device | str = "cpu",
    obs_scale: Sequence[float] | None = None,
    distance_spans: Sequence[float] | None = None,
    action_spans: Sequence[float] | None = None,
    proposition_inputs: Sequence[tuple[int, int]] | None = None,
) -> SACAgent:
    """Build SAC's networks and optimisers on `device` (actions in [-1, 1]^action_dim).

    `obs_scale` (obs_dim,) multiplies observations inside the networks (`EnvInfo.input_scale`);
    `distance_spans` (obs_dim,) marks the distance-coded ones (`EnvInfo.distance_spans`), read as
    `config.distance_inputs` says. Both are saved with the weights, so a rebuilt agent gets them
    back from `load_state_dict`. `action_spans` (action_dim,): each actuator's responsive range
    (`EnvInfo.action_spans`), the actor's range under `config.action_range` "responsive" (kept in
    the agent's `spec()`). `proposition_inputs`: each proposition's sensor block
    (`EnvInfo.proposition_inputs`), read by role under `config.goal_inputs` "propositions" (kept in
    the spec too). `goal_dim` is the size of one goal; networks that read the next goal as well
    (`config.next_goal_share` > 0) take two.
    """
    dev = torch.device(device)
    goal_dim *= 2 if config.next_goal_share > 0 else 1
    coding = config.distance_inputs
    spans = distance_spans if coding != "raw" else None
    scale = None
    if config.action_range == "responsive":
        if not action_spans:
            raise ValueError("action_range 'responsive' needs the env's action spans (EnvInfo.action_spans)")
        scale = action_spans
    def roles() -> PropositionRoles | None:
        if config.goal_inputs == "flat":
            return None
        if not proposition_inputs:
            raise ValueError("goal_inputs 'propositions' needs the env's proposition sensor blocks (EnvInfo.proposition_inputs)")
        return PropositionRoles(proposition_inputs, obs_dim, goal_dim, config.role_width)

    actor = SquashedGaussianActor(
        FlatEncoder((obs_dim,), obs_scale, spans, coding), goal_dim, action_dim, config.hidden, scale, roles()
    ).to(dev)  # fmt: skip
    critic = TwinQCritic(FlatEncoder((obs_dim,), obs_scale, spans, coding), goal_dim, action_dim, config.hidden, scale, roles()).to(dev)
    critic_target = copy.deepcopy(critic).requires_grad_(False)
    log_alpha = torch.tensor(float(np.log(config.init_alpha)), device=dev, requires_grad=True)
    return SACAgent(
        actor=actor,
        critic=critic,
        critic_target=critic_target,
        log_alpha=log_alpha,
        actor_opt=torch.optim.Adam(actor.parameters(), lr=config.actor_lr),
        critic_opt=torch.optim.Adam(critic.parameters(), lr=config.critic_lr),
        alpha_opt=torch.optim.Adam([log_alpha], lr=config.alpha_lr) if config.autotune_alpha else None,
        config=config,
        target_entropy=config.target_entropy_per_dim * action_dim,
        device=dev,
    )
