"""`Learner`: what every goal-conditioned low-level learner (SAC, Double DQN) offers the rest of ltlx.

The training loop acts and updates through it; the explorer, the baselines and the evaluation
read values and features through it and rebuild saved learners from `spec()` with
`ltlx.agents.spec.build_learner`, so none of them needs to know which learner it holds.

Values are V(s, g) and Q(s, g, a) of the goal-conditioned critic as the learner itself estimates
them, unclipped: SAC takes min(Q1, Q2) at π's mean action, DQN max_a Q(s, g, a).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    import torch

    from ltlx.agents.networks import FrozenCriticBody
    from ltlx.buffers.replay import Batch


class Learner(Protocol):
    device: torch.device
    loss_names: tuple[str, ...]
    """The keys of `update`'s result, so metrics.csv has fixed columns from the first row."""

    @property
    def reads_next_goal(self) -> bool:
        """Whether `act` also takes `next_goal=` (n, dim), the goal each row pursues after its
        current one (`SACConfig.next_goal_share`); callers pass it only then."""
        ...

    def act(self, obs: np.ndarray, goal: np.ndarray, *, explore: bool, step: int, **noise: np.ndarray) -> np.ndarray:
        """Actions for a batch of (obs, goal) rows. `noise`: `noise=ε` from the training loop's
        colored-noise stream, passed only when one is configured (continuous actions);
        `next_goal=` for a learner that `reads_next_goal`; and `epsilon_floor=` (n,), the least
        ε of each exploring row, passed only when `explorer.label_count_epsilon` is set
        (discrete actions)."""
        ...

    def forget(self, rows: np.ndarray) -> None:
        """Sub-envs (indices into the batch rows of `act`) whose episode starts again: what the
        learner keeps per sub-env about the current pursuit is cleared (DQN's loop guard). Every
        loop whose `act` rows are its sub-envs calls it when it resets them or starts a new task."""
        ...

    def update(self, batch: Batch[torch.Tensor]) -> dict[str, float]:
        """One gradient step from a (relabelled) minibatch; returns the `loss_names` metrics."""
        ...

    def value(self, obs: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """V(s_k, g_k) for row-aligned observations (n, ...) and multi-hot goals (n, dim): float32 (n,)."""
        ...

    def action_value(self, obs: np.ndarray, goal: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Q(s_k, g_k, a_k) for row-aligned observations, goals and actions: float32 (n,)."""
        ...

    def frozen_features(self) -> FrozenCriticBody:
        """A frozen copy of the critic's body: its penultimate activations are LSPI's ψ(s)."""
        ...

    def spec(self) -> dict[str, Any]:
        """How to rebuild this learner (kind, sizes, hyperparameters) as plain data."""
        ...

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...
