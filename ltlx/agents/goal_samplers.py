"""Where the low-level learner's goals come from during collection.

The training loop asks a `GoalSampler` for a new goal whenever a sub-env's goal ends. The
explorer (the high-level issue) plugs in its own sampler; `SingleEdgeGoalSampler` is the simple
one used to train and benchmark the learner on its own.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ltlx.taskgraph.goals import Goal, GoalLayout, GoalType


class GoalSampler(Protocol):
    def sample(self, env_ids: np.ndarray, obs: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> list[Goal]:
        """One goal per row for the sub-envs `env_ids` (int (K,)).

        obs: the sub-envs' current observations (K, ...); labels: their current labels, bool
        (K, P) in proposition order. Goals must fit the learner's goal space. `rng` is the
        training loop's generator, so checkpoints cover the sampler's randomness.
        """
        ...


class SingleEdgeGoalSampler:
    """reach(X) ∧ maintain(!Y): X false now, Y ≠ X false now (so the goal is neither done nor lost at once).

    The maintain literal is added with probability `maintain_prob` when the goal space has
    maintain(!p); otherwise goals are reach(X) alone.
    """

    def __init__(self, layout: GoalLayout, maintain_prob: float = 1.0) -> None:
        if not 0.0 <= maintain_prob <= 1.0:
            raise ValueError(f"maintain_prob must be in [0, 1], got {maintain_prob}")
        if GoalType.REACH_POS not in layout.types:
            raise ValueError(f"goal space {layout.space.value!r} has no reach(p) goals")
        self.layout = layout
        self.maintain_prob = maintain_prob if GoalType.MAINTAIN_NEG in layout.types else 0.0

    def sample(self, env_ids: np.ndarray, obs: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> list[Goal]:
        props = self.layout.propositions
        goals = []
        for label in np.asarray(labels, dtype=bool):
            # Prefer propositions that are false now; if all are true, any will do.
            free = [p for p, v in zip(props, label, strict=True) if not v] or list(props)
            reach = free[rng.integers(len(free))]
            others = [p for p in free if p != reach]
            with_maintain = rng.random() < self.maintain_prob and others
            maintain = {others[rng.integers(len(others))]: False} if with_maintain else {}
            goals.append(Goal.of(reach={reach: True}, maintain=maintain))
        return goals
