"""PPO for LTL2Action (torch-ac's algorithm; spec baselines.md §3.6, zoneenv.md §8.2).

Algorithm (pure tensor functions): `gae` and `ppo_losses`. Plumbing: `LTL2ActionAgent`, the
actor-critic with its optimiser, a cache of formula graphs, and `update` over a rollout.

As in torch-ac: advantages are not normalised, the value loss is clipped like the policy ratio,
loss = policy − entropy_coef · entropy + value_loss_coef · value, gradients clipped to
`max_grad_norm`, Adam with eps 1e-8; a `done` (termination or truncation) stops bootstrapping.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from ltlx.agents.optimizers import restore_optimizer
from ltlx.baselines.ltl2action.config import PPOConfig
from ltlx.baselines.ltl2action.graph import FormulaGraph, Vocabulary, batch_graphs, build_graph
from ltlx.baselines.ltl2action.model import ActorCritic
from ltlx.ltl.formula import Formula


# ---- algorithm: pure functions -----------------------------------------------------------------------


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, last_value: torch.Tensor, gamma: float, lam: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalised advantage estimation over a (T, N) rollout.

    dones[t] is True when the step t → t+1 ended the task, so values[t + 1] (or last_value after
    the final step) belongs to a new task and is not bootstrapped. Returns (advantages, returns).
    """
    steps = rewards.shape[0]
    adv = torch.zeros_like(rewards)
    running = torch.zeros_like(last_value)
    for t in reversed(range(steps)):
        next_value = last_value if t == steps - 1 else values[t + 1]
        mask = (~dones[t]).float()
        delta = rewards[t] + gamma * next_value * mask - values[t]
        running = delta + gamma * lam * mask * running
        adv[t] = running
    return adv, adv + values


def ppo_losses(
    log_prob: torch.Tensor,
    old_log_prob: torch.Tensor,
    advantages: torch.Tensor,
    value: torch.Tensor,
    old_value: torch.Tensor,
    returns: torch.Tensor,
    clip_eps: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """(clipped surrogate policy loss, clipped value loss), each a mean over the minibatch."""
    ratio = torch.exp(log_prob - old_log_prob)
    surrogate = torch.minimum(ratio * advantages, torch.clamp(ratio, 1.0 - clip_eps, 1.0 + clip_eps) * advantages)
    value_clipped = old_value + torch.clamp(value - old_value, -clip_eps, clip_eps)
    value_loss = torch.maximum((value - returns) ** 2, (value_clipped - returns) ** 2)
    return -surrogate.mean(), value_loss.mean()


# ---- plumbing -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Rollout:
    """One rollout, flattened to (T·N, ...) in time-major order."""

    obs: torch.Tensor
    formulas: tuple[Formula, ...]
    actions: torch.Tensor
    log_probs: torch.Tensor
    values: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor


class LTL2ActionAgent:
    """The actor-critic, its optimiser and a cache of formula graphs."""

    loss_names = ("losses/policy", "losses/value", "losses/entropy", "losses/grad_norm")

    def __init__(self, obs_dim: int, propositions: Sequence[str], *, action_dim: int, discrete: bool, config: PPOConfig, device: torch.device | str = "cpu") -> None:
        self.config = config
        self.device = torch.device(device)
        self.vocab = Vocabulary(tuple(propositions))
        self.model = ActorCritic(obs_dim, self.vocab.size, action_dim=action_dim, discrete=discrete).to(self.device)
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=config.lr, eps=config.adam_eps)
        self._graphs: dict[Formula, FormulaGraph] = {}

    def embed(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """Formula embeddings (len(formulas), 32); each distinct formula goes through the R-GCN once."""
        index: dict[Formula, int] = {}
        rows = [index.setdefault(f, len(index)) for f in formulas]
        graphs = []
        for f in index:
            if f not in self._graphs:
                if len(self._graphs) > 100_000:
                    self._graphs.clear()
                self._graphs[f] = build_graph(f, self.vocab)
            graphs.append(self._graphs[f])
        g = batch_graphs(graphs)
        g = FormulaGraph(*(t.to(self.device) for t in (g.categories, g.src, g.dst, g.edge_type, g.roots)))
        return self.model.formula_encoder(g)[torch.tensor(rows, device=self.device)]

    @torch.no_grad()
    def act(self, obs: np.ndarray, formulas: Sequence[Formula], *, deterministic: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(actions, log π(actions), V) for a batch; deterministic takes the mode / the mean."""
        o = torch.as_tensor(np.asarray(obs), dtype=torch.float32, device=self.device)
        dist, value = self.model(o, self.embed(formulas))
        if deterministic:
            action = dist.probs.argmax(-1) if self.model.discrete else dist.mean  # type: ignore[attr-defined]
        else:
            action = dist.sample()
        return action.cpu().numpy(), dist.log_prob(action).cpu().numpy(), value.cpu().numpy()

    @torch.no_grad()
    def value(self, obs: np.ndarray, formulas: Sequence[Formula]) -> np.ndarray:
        o = torch.as_tensor(np.asarray(obs), dtype=torch.float32, device=self.device)
        return self.model(o, self.embed(formulas))[1].cpu().numpy()

    def update(self, rollout: Rollout, rng: np.random.Generator) -> dict[str, float]:
        """`epochs` passes of shuffled minibatches over the rollout; mean losses."""
        cfg = self.config
        n = rollout.obs.shape[0]
        sums = dict.fromkeys(self.loss_names, 0.0)
        count = 0
        for _ in range(cfg.epochs):
            order = rng.permutation(n)
            for start in range(0, n, cfg.batch_size):
                idx = order[start : start + cfg.batch_size]
                t_idx = torch.as_tensor(idx, device=self.device)
                dist, value = self.model(rollout.obs[t_idx], self.embed([rollout.formulas[i] for i in idx]))
                policy_loss, value_loss = ppo_losses(
                    dist.log_prob(rollout.actions[t_idx]), rollout.log_probs[t_idx], rollout.advantages[t_idx],
                    value, rollout.values[t_idx], rollout.returns[t_idx], cfg.clip_eps,
                )  # fmt: skip
                entropy = dist.entropy().mean()
                loss = policy_loss - cfg.entropy_coef * entropy + cfg.value_loss_coef * value_loss
                self.optimizer.zero_grad()
                loss.backward()
                grad_norm = torch.nn.utils.clip_grad_norm_(self.model.parameters(), cfg.max_grad_norm)
                self.optimizer.step()
                for k, v in zip(self.loss_names, (policy_loss, value_loss, entropy, grad_norm), strict=True):
                    sums[k] += float(v.detach())
                count += 1
        return {k: v / count for k, v in sums.items()}

    def state_dict(self) -> dict[str, Any]:
        return {"model": self.model.state_dict(), "optimizer": self.optimizer.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.model.load_state_dict(state["model"])
        restore_optimizer(self.optimizer, state["optimizer"])
