"""Goal-conditioned Double DQN for discrete actions (MiniGrid): pure losses and one explicit update step.

R of §3.1 is in {-1, 0, 1} and ends the goal when non-zero, so every return lies in [-1, 1]; the
target is clipped to `value_bounds` to keep early bootstrapping from drifting outside it.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from ltlx.agents.config import DQNConfig
from ltlx.agents.networks import CNNEncoder, FlatEncoder, FrozenCriticBody, GoalQNetwork, OneHotEncoder, PropositionRoles
from ltlx.agents.optimizers import restore_optimizer
from ltlx.agents.self_loops import LoopGuard, SelfLoopGuard
from ltlx.agents.spec import plain_fields
from ltlx.buffers.replay import Batch


# ---- algorithm: pure functions ---------------------------------------------------------------------


def epsilon_at(step: int, config: DQNConfig) -> float:
    """Linear ε schedule over env steps."""
    frac = min(step / config.eps_decay_steps, 1.0)
    return config.eps_start + frac * (config.eps_end - config.eps_start)


def epsilons_at(steps: np.ndarray, config: DQNConfig) -> np.ndarray:
    """`epsilon_at` for an array of step counts (float64, same shape)."""
    frac = np.minimum(np.asarray(steps, dtype=np.float64) / config.eps_decay_steps, 1.0)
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
    obs_shape: tuple[int, ...]
    categories: tuple[int, ...] | None
    """Per-feature cardinalities of the one-hot encoder (None for the other encoders)."""
    """The observation shape the encoder was built for (kept for `spec`)."""
    device: torch.device
    num_updates: int = 0
    goal_steps: dict[bytes, int] = field(default_factory=dict)
    """With `config.eps_per_goal`: exploring steps taken so far under each goal (keyed by its
    multi-hot vector's bytes, or by its reach entries' with `clock_mask`), the clock of that
    goal's ε schedule."""
    clock_mask: np.ndarray | None = None
    """Bool (goal_dim,): the goal entries that name a goal's ε clock (its reach literals, for
    `config.eps_goal_clock: reach`); None: every entry."""
    self_loops: SelfLoopGuard | None = None
    """With `config.self_loop_guard`: the actions each sub-env's current observation rules out."""
    loops: dict[bool, LoopGuard] = field(default_factory=dict)
    """With `config.loop_guard`, per stream of calls (exploring: a training loop; greedy: an
    evaluation): the actions each sub-env took in each observation of its pursuit. Two streams, so
    that an evaluation run in the middle of training never rules out a training row's actions; a
    pursuit lives within one chunk of a loop, so checkpoints do not carry the records."""
    q_average: GoalQNetwork | None = None
    """With `config.act_average`: the moving average of `q_net`'s weights that greedy actions come from."""
    loss_names: ClassVar[tuple[str, ...]] = ("losses/td", "losses/q_mean")

    @property
    def reads_next_goal(self) -> bool:
        """Double DQN reads the current goal alone."""
        return False

    @torch.no_grad()
    def act(self, obs: np.ndarray, goal: np.ndarray, *, explore: bool, step: int, epsilon_floor: np.ndarray | None = None) -> np.ndarray:
        """ε-greedy actions (ε from the schedule at env step `step`, at least `epsilon_floor`
        (n,) where given) or greedy ones; with `config.self_loop_guard` and `config.loop_guard`,
        greedy and random actions alike among those not ruled out, and with
        `config.random_action_floor`, random ones among those valued above the floor."""
        o = torch.as_tensor(obs, device=self.device)
        g = torch.as_tensor(goal, dtype=torch.float32, device=self.device)
        q = (self.q_net if explore or self.q_average is None else self.q_average)(o, g)
        banned = None
        if self.config.self_loop_guard:
            if self.self_loops is None:
                self.self_loops = SelfLoopGuard(self.num_actions)
            banned = torch.as_tensor(self.self_loops.banned(obs), device=self.device)
        if self.config.loop_guard:
            stream = self.loops.setdefault(explore, LoopGuard(self.num_actions))
            looped = torch.as_tensor(stream.banned(obs, goal), device=self.device)
            if banned is not None:  # where the two rule out every action, the self-loop rule alone holds
                looped &= ~(banned | looped).all(dim=-1, keepdim=True)
                banned = banned | looped
            else:
                banned = looped
        if banned is not None:
            q = q.masked_fill(banned, -torch.inf)
        greedy = q.argmax(dim=-1)
        if explore:
            # torch's RNG, so seeding and checkpoints cover exploration noise in one place
            n = greedy.shape[0]
            allowed = None if banned is None else ~banned
            if self.config.random_action_floor is not None:
                above = q > self.config.random_action_floor  # banned actions are at -inf
                fallback = allowed if allowed is not None else torch.ones_like(above)
                allowed = torch.where(above.any(dim=-1, keepdim=True), above, fallback)
            if allowed is None:
                random_actions = torch.randint(self.num_actions, (n,), device=self.device)
            else:
                random_actions = torch.multinomial(allowed.float(), 1).squeeze(-1)
            epsilon: float | torch.Tensor = epsilon_at(step, self.config)
            if self.config.eps_per_goal:
                epsilon = torch.as_tensor(epsilons_at(self._advance_goal_steps(goal), self.config), device=self.device)
            if epsilon_floor is not None:
                epsilon = torch.clamp(torch.as_tensor(epsilon, dtype=torch.float64, device=self.device),
                                      min=torch.as_tensor(epsilon_floor, dtype=torch.float64, device=self.device))  # fmt: skip
            explore_mask = torch.rand(n, device=self.device) < epsilon
            greedy = torch.where(explore_mask, random_actions, greedy)
        actions = greedy.cpu().numpy()
        if self.self_loops is not None and self.config.self_loop_guard:
            self.self_loops.record(obs, actions)
        if self.config.loop_guard:
            self.loops[explore].record(obs, actions)
        return actions

    def forget(self, rows: np.ndarray) -> None:
        """Sub-envs whose episode starts again: the loop guard's records of them are cleared, in
        both streams (an evaluation's forgetting costs a training pursuit its record, nothing more)."""
        for stream in self.loops.values():
            stream.forget(rows)

    def _advance_goal_steps(self, goal: np.ndarray) -> np.ndarray:
        """Each row's goal's exploring steps before this one; then counts this step."""
        rows = np.asarray(goal, dtype=np.float32)
        if self.clock_mask is not None:
            rows = rows * self.clock_mask
        keys = [row.tobytes() for row in rows]
        before = np.empty(len(keys), dtype=np.int64)
        for k, key in enumerate(keys):
            before[k] = self.goal_steps.get(key, 0)
            self.goal_steps[key] = before[k] + 1
        return before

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
        if self.q_average is not None:
            with torch.no_grad():
                for t, s in zip(self.q_average.parameters(), self.q_net.parameters(), strict=True):
                    t.lerp_(s, cfg.act_average)
        return {"losses/td": loss.item(), "losses/q_mean": q_taken.mean().item()}

    @torch.no_grad()
    def value(self, obs: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """V(s, g) = max_a Q(s, g, a) per row (float32 (n,))."""
        o = torch.as_tensor(obs, device=self.device)
        g = torch.as_tensor(goal, dtype=torch.float32, device=self.device)
        return self.q_net(o, g).max(dim=-1).values.cpu().numpy()

    @torch.no_grad()
    def action_value(self, obs: np.ndarray, goal: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Q(s, g, a) per row for discrete actions a (float32 (n,))."""
        o = torch.as_tensor(obs, device=self.device)
        g = torch.as_tensor(goal, dtype=torch.float32, device=self.device)
        a = torch.as_tensor(action, device=self.device).long().view(-1, 1)
        return self.q_net(o, g).gather(-1, a).squeeze(-1).cpu().numpy()

    def frozen_features(self) -> FrozenCriticBody:
        """The Q-network without its output layer; its input's goal slots are the ones
        `FrozenCriticBody` fills with zeros."""
        return FrozenCriticBody(self.q_net.encoder, self.q_net.head[:-1], self.q_net.roles, self.q_net.goal_dim)

    def spec(self) -> dict[str, Any]:
        spec = {"algo": "dqn", "obs_shape": list(self.obs_shape), "goal_dim": self.q_net.goal_dim,
                "num_actions": int(self.num_actions), "config": plain_fields(self.config)}  # fmt: skip
        if self.categories is not None:
            spec["categories"] = list(self.categories)
        if self.q_net.roles is not None:
            spec["proposition_inputs"] = self.q_net.roles.spans()
        return spec

    def state_dict(self) -> dict[str, Any]:
        state: dict[str, Any] = {
            "q_net": self.q_net.state_dict(),
            "q_target": self.q_target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "num_updates": self.num_updates,
        }
        if self.config.eps_per_goal:  # as tensors: checkpoints load with weights_only=True
            goal_dim = self.q_net.goal_dim
            keys = [np.frombuffer(key, dtype=np.float32) for key in self.goal_steps]
            state["goal_steps"] = {
                "goals": torch.from_numpy(np.stack(keys) if keys else np.zeros((0, goal_dim), np.float32)),
                "steps": torch.tensor(list(self.goal_steps.values()), dtype=torch.int64),
            }
        if self.self_loops is not None:
            state["self_loops"] = self.self_loops.state_dict()
        if self.q_average is not None:
            state["q_average"] = self.q_average.state_dict()
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.q_net.load_state_dict(state["q_net"])
        self.q_target.load_state_dict(state["q_target"])
        if self.q_average is not None:
            self.q_average.load_state_dict(state["q_average"])
        restore_optimizer(self.optimizer, state["optimizer"])
        self.num_updates = int(state["num_updates"])
        saved = state.get("goal_steps")
        self.goal_steps = {} if saved is None else {
            goal.numpy().astype(np.float32).tobytes(): int(n) for goal, n in zip(saved["goals"], saved["steps"], strict=True)
        }
        if "self_loops" in state:
            self.self_loops = SelfLoopGuard(self.num_actions)
            self.self_loops.load_state_dict(state["self_loops"])


def make_dqn(
    obs_shape: tuple[int, ...], goal_dim: int, num_actions: int, config: DQNConfig, device: torch.device | str = "cpu",
    categories: tuple[int, ...] | None = None, reach_mask: np.ndarray | None = None,
    proposition_inputs: Sequence[tuple[int, int]] | None = None,
) -> DQNAgent:
    """Build the Q-network (MLP, one-hot or CNN encoder per `config.encoder`), its target and optimiser.
    `categories`: the one-hot encoder's per-feature cardinalities (`networks.categories_of`);
    `reach_mask`: bool (goal_dim,), the goal vector's reach entries (`GoalLayout.reach_mask`), which
    name the ε clocks under `eps_goal_clock: reach` (a learner rebuilt only to act, from a saved
    policy's spec, has none and needs none); `proposition_inputs`: each proposition's block of the
    flat observation (`EnvInfo.proposition_blocks`), read by role under `config.goal_inputs`
    "propositions"."""
    clock_mask = None
    if config.clock_by_reach and reach_mask is not None:
        if np.shape(reach_mask) != (goal_dim,):
            raise ValueError(f"reach_mask: expected {goal_dim} entries, got shape {np.shape(reach_mask)}")
        clock_mask = np.asarray(reach_mask, dtype=np.float32)
    dev = torch.device(device)
    encoder: nn.Module
    if config.encoder == "onehot":
        if categories is None or len(categories) != math.prod(obs_shape):
            raise ValueError(f"encoder 'onehot' needs one cardinality per observation feature ({math.prod(obs_shape)})")
        encoder = OneHotEncoder(categories)
    else:
        categories = None
        encoder = CNNEncoder(obs_shape, patch=config.cnn_patch) if config.encoder == "cnn" else FlatEncoder(obs_shape)
    roles = None
    if config.goal_inputs == "propositions":
        if not proposition_inputs:
            raise ValueError("goal_inputs 'propositions' needs the env's proposition blocks (EnvInfo.proposition_blocks)")
        roles = PropositionRoles(proposition_inputs, int(encoder.out_dim), goal_dim, config.role_width)
    q_net = GoalQNetwork(encoder, goal_dim, num_actions, config.hidden, roles).to(dev)
    q_target = copy.deepcopy(q_net).requires_grad_(False)
    return DQNAgent(
        q_net=q_net,
        q_target=q_target,
        q_average=copy.deepcopy(q_net).requires_grad_(False) if config.act_average > 0 else None,
        optimizer=torch.optim.Adam(q_net.parameters(), lr=config.lr),
        config=config,
        num_actions=num_actions,
        obs_shape=tuple(obs_shape),
        categories=None if categories is None else tuple(categories),
        device=dev,
        clock_mask=clock_mask,
    )
