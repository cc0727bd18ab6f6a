"""Self-loop guard: a discrete action that just left a sub-env's observation unchanged is not taken
again until the observation changes.

A greedy goal-conditioned Q-policy in a deterministic env can stall on an action that does
nothing — FORWARD into a wall, PICKUP with nothing in front, DROP with empty hands in MiniGrid.
Such an action's value is γ·V(s), within (1 − γ)·V(s) of the best action's (1–2 % at γ = 0.98),
a margin that function approximation easily gets wrong; and once it is the argmax it stays the
argmax, because the observation it leads to is the one it was chosen in. Measured on MiniGrid's
reference layout: the learner of a 600k-step explorer run, handed the optimal subgoals, spent
every greedy step on such actions and never picked up the first key; with the guard the same
weights picked it up in 40 of 40 episodes (BENCHMARKS "Stalls in place: the self-loop guard").

The rule is exact where an unchanged observation means an unchanged state and the dynamics are
deterministic (repeating the action cannot do anything else); it is an assumption elsewhere, so
it is an option (`agent.dqn.self_loop_guard`). Each row of the batch is one sub-env, in the same
order at every call; when every action has been ruled out in an observation (nothing changes it)
the row's rule is lifted. The rule is learned from the action the learner chose: where a caller
replaces it (evaluation ε), a replacement that changed nothing rules out the chosen action for as
long as the observation stays, which costs at most that action in that observation.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch


class SelfLoopGuard:
    """Per sub-env: the last observation, the action taken in it, and the actions known to leave it unchanged."""

    def __init__(self, num_actions: int) -> None:
        self.num_actions = num_actions
        self.last_obs: np.ndarray | None = None
        self.last_action: np.ndarray | None = None
        self.ruled_out = np.zeros((0, num_actions), dtype=bool)

    def banned(self, obs: np.ndarray) -> np.ndarray:
        """Bool (n, num_actions): the actions not to take in each row's observation `obs` (n, ...)."""
        obs = np.asarray(obs)
        n = len(obs)
        if self.last_obs is None or self.last_obs.shape != obs.shape:  # a new batch of sub-envs
            self.ruled_out = np.zeros((n, self.num_actions), dtype=bool)
            return self.ruled_out.copy()
        same = (obs == self.last_obs).reshape(n, -1).all(axis=1)
        self.ruled_out[~same] = False
        self.ruled_out[np.flatnonzero(same), self.last_action[same]] = True
        self.ruled_out[self.ruled_out.all(axis=1)] = False
        return self.ruled_out.copy()

    def record(self, obs: np.ndarray, actions: np.ndarray) -> None:
        """The actions (n,) taken in observations `obs`."""
        self.last_obs = np.array(obs, copy=True)
        self.last_action = np.asarray(actions, dtype=np.int64).copy()

    def state_dict(self) -> dict[str, Any]:
        if self.last_obs is None or self.last_action is None:
            return {}
        return {"last_obs": torch.from_numpy(self.last_obs.copy()), "last_action": torch.from_numpy(self.last_action.copy()),
                "ruled_out": torch.from_numpy(self.ruled_out.copy())}  # fmt: skip

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if not state:
            self.last_obs, self.last_action = None, None
            self.ruled_out = np.zeros((0, self.num_actions), dtype=bool)
            return
        self.last_obs = state["last_obs"].numpy().copy()
        self.last_action = state["last_action"].numpy().astype(np.int64)
        self.ruled_out = state["ruled_out"].numpy().astype(bool)
