"""Memory for a memoryless learner: the observation extended by the views that came before it.

MiniGrid's egocentric 7 × 7 view does not say which side of a wall the agent is on. Carrying the
green key, "facing the open red door from the left room" (go through) and "facing it from the
middle room" (turn round) can be the same view, and a policy of the view alone must act the same
in both. The views just before tell them apart: the turns that led up to this one showed the room.

`env.kwargs.history: k` (read by `ltlx.envs.vector.make_vector_env`, not passed to the env) gives
the learner the last k *distinct* observations, newest first, concatenated along the last axis:
(D,) becomes (k·D,), an H × W × C image becomes H × W × k·C. Newest first keeps the current
observation at the offsets the env documents, so per-proposition blocks (`EnvInfo.proposition_blocks`)
still name the current view; the older views are extra features.

Distinct, not the last k steps: a step that leaves the observation as it was (FORWARD into a wall)
adds nothing. So an unchanged observation still means an unchanged state, which the self-loop
guard relies on (`ltlx.agents.self_loops`), stalling does not wipe the memory, and k views reach
further back than k steps. At reset every slot holds the first observation: nothing came before.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ltlx.envs.catalog import env_info


class DistinctHistory(gym.Wrapper[np.ndarray, Any, np.ndarray, Any]):
    """The last `length` distinct observations of `env`, newest first, as one Box observation."""

    def __init__(self, env: gym.Env[Any, Any], length: int) -> None:
        if not isinstance(length, int) or isinstance(length, bool) or length < 2:
            raise ValueError(f"history must be an int >= 2 (1: no history), got {length!r}")
        space = env.observation_space
        if not isinstance(space, spaces.Box) or not space.shape:
            raise ValueError(f"history needs a Box observation with a shape, got {space}")
        super().__init__(env)
        self.length = length
        self.observation_space = spaces.Box(
            np.concatenate([space.low] * length, axis=-1), np.concatenate([space.high] * length, axis=-1), dtype=space.dtype
        )
        self._views: list[np.ndarray] = []

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        first = np.array(obs, copy=True)
        self._views = [first] * self.length
        return self._observation(), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not np.array_equal(obs, self._views[0]):
            self._views = [np.array(obs, copy=True), *self._views[:-1]]
        return self._observation(), reward, terminated, truncated, info

    def _observation(self) -> np.ndarray:
        return np.concatenate(self._views, axis=-1)


def history_length(kwargs: dict[str, Any], env: str) -> int:
    """Pop `history` from env kwargs: how many distinct observations the learner sees (1: the env's
    own). `env`: a catalog name or gymnasium id. ValueError for an env whose learners rescale its
    features by position (`EnvInfo.input_scale`, `distance_inputs`: ZoneEnv's accelerometer and
    lidar), which know the features of one observation only."""
    length = kwargs.pop("history", 1)
    if not isinstance(length, int) or isinstance(length, bool) or length < 1:
        raise ValueError(f"history must be a positive int (1: the env's own observation), got {length!r}")
    if length > 1:
        try:
            info = env_info(env)
        except KeyError:  # a gymnasium id ltlx does not list: its learners map no features by position
            return length
        if info.input_scale or info.distance_inputs:
            raise ValueError(f"history: {info.name}'s learners rescale its observation features by position, for one observation only; "
                             "history is for envs without (minigrid, toy)")  # fmt: skip
    return length


def with_history(env: gym.Env[Any, Any], length: int) -> gym.Env[Any, Any]:
    """`env` as the learner sees it with `history_length`'s `length`: itself for 1."""
    return env if length == 1 else DistinctHistory(env, length)
