"""A tiny grid with three propositions, for tests that train in seconds.

Description: a `size` × `size` grid (5 × 5 by default) that wraps around at its edges (a torus),
so every action moves the agent and tests exercise goal conditioning rather than wall handling.
Each reset draws a fresh layout from the env's seeded RNG: three distinct cells for the
propositions a, b, c and a start cell on none of them. `reset(seed=k)` therefore gives a
reproducible layout.

Propositions: `a`, `b`, `c`; a proposition holds while the agent is in its cell.

Variants:
- `ToyGridEnv` (`ltlx/Toy-v0`): Discrete(4) actions (right, up, left, down), one cell per step.
  Observations are symbolic (`obs_mode="symbolic"`, 8 floats) or an RGB image
  (`obs_mode="rgb"`, uint8 of shape (2·size, 2·size, 3)) for the CNN encoder.
- `ToyContinuousEnv` (`ltlx/ToyContinuous-v0`): Box(-1, 1, (2,)) velocity actions; the agent
  moves `speed · action` in the continuous (wrapped) square [0, size)², a miniature ZoneEnv.

Symbolic observation: the agent position / size, then for each proposition in order the shortest
wrapped offset (cell centre − agent) / size, each coordinate in [-0.5, 0.5): 2 + 2·3 = 8 floats.

Reward and termination: the env's own reward is 0 and it never terminates; goals (§3.1) are
scored by the learner from `info["label"]`, and the registered TimeLimit truncates episodes.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ltlx.envs.catalog import ENVS

PROPOSITIONS: tuple[str, ...] = ENVS["toy"].propositions

# Discrete moves as (dx, dy): right, up, left, down.
_MOVES = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]], dtype=np.int64)

# One RGB colour per proposition, in proposition order; the agent is drawn white.
_COLOURS = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255]], dtype=np.uint8)


class _ToyBase(gym.Env[np.ndarray, Any]):
    """Layout, labels and symbolic observations shared by both variants."""

    metadata = {"render_modes": []}
    propositions: tuple[str, ...] = PROPOSITIONS

    def __init__(self, size: int = 5) -> None:
        if size < 3:
            raise ValueError(f"size must be at least 3 to place three propositions and a start, got {size}")
        self.size = size
        self.prop_cells = np.zeros((len(self.propositions), 2), dtype=np.int64)
        self.pos = np.zeros(2, dtype=np.float64)
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (2 + 2 * len(self.propositions),), np.float32)

    def _place(self) -> None:
        cells = self.np_random.choice(self.size * self.size, size=len(self.propositions) + 1, replace=False)
        xy = np.stack([cells % self.size, cells // self.size], axis=1)
        self.prop_cells = xy[:-1]
        self.pos = xy[-1].astype(np.float64) + 0.5  # cell centre

    def _cell(self) -> np.ndarray:
        return np.clip(np.floor(self.pos), 0, self.size - 1).astype(np.int64)

    def label(self) -> tuple[str, ...]:
        """The sorted tuple of propositions that hold now."""
        cell = self._cell()
        return tuple(p for p, c in zip(self.propositions, self.prop_cells, strict=True) if (c == cell).all())

    def _symbolic_obs(self) -> np.ndarray:
        # Shortest displacement on the torus, so the offset points the way the agent should go.
        half = self.size / 2
        offsets = (np.mod(self.prop_cells + 0.5 - self.pos + half, self.size) - half) / self.size
        return np.concatenate([self.pos / self.size, offsets.reshape(-1)]).astype(np.float32)

    def _obs(self) -> np.ndarray:
        return self._symbolic_obs()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._place()
        return self._obs(), {"label": self.label()}


class ToyGridEnv(_ToyBase):
    """Discrete-action toy grid (`ltlx/Toy-v0`)."""

    def __init__(self, size: int = 5, obs_mode: str = "symbolic") -> None:
        super().__init__(size)
        if obs_mode not in ("symbolic", "rgb"):
            raise ValueError(f"obs_mode must be 'symbolic' or 'rgb', got {obs_mode!r}")
        self.obs_mode = obs_mode
        self.action_space = gym.spaces.Discrete(len(_MOVES))
        if obs_mode == "rgb":
            self.observation_space = gym.spaces.Box(0, 255, (2 * size, 2 * size, 3), np.uint8)

    def _obs(self) -> np.ndarray:
        if self.obs_mode == "symbolic":
            return self._symbolic_obs()
        # Each cell is 2×2 pixels: the proposition colour fills it, and the agent takes the top-left
        # pixel of its cell, so a proposition cell stays visible while the agent stands on it.
        img = np.zeros((2 * self.size, 2 * self.size, 3), dtype=np.uint8)
        for colour, (x, y) in zip(_COLOURS, self.prop_cells, strict=False):
            img[2 * y : 2 * y + 2, 2 * x : 2 * x + 2] = colour
        ax, ay = self._cell()
        img[2 * ay, 2 * ax] = 255
        return img

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        move = _MOVES[int(action)]
        self.pos = np.mod(self._cell() + move, self.size).astype(np.float64) + 0.5
        return self._obs(), 0.0, False, False, {"label": self.label()}


class ToyContinuousEnv(_ToyBase):
    """Continuous-action toy grid (`ltlx/ToyContinuous-v0`): velocity control, like a tiny ZoneEnv."""

    def __init__(self, size: int = 5, speed: float = 0.5) -> None:
        super().__init__(size)
        self.speed = speed
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        # Wrap around; floor() of a position in [0, size) always names a cell of the grid.
        self.pos = np.mod(self.pos + self.speed * a, self.size)
        return self._obs(), 0.0, False, False, {"label": self.label()}
