"""The one way ltlx builds vector envs: batched where the env has its own (ZoneEnv), else sync.

Training, evaluation and the baselines all step `make_vector_env(...)`; the autoreset convention is
an argument (NEXT_STEP unless a loop resets sub-envs itself), published as
`env.metadata["autoreset_mode"]` by both kinds. The kwarg `history` is ltlx's own
(`ltlx.envs.history`): each sub-env is wrapped, in a sync vector env.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
from gymnasium.vector import AutoresetMode, VectorEnv

import ltlx.envs.registry  # noqa: F401  (registers the env ids)
from ltlx.envs.catalog import ENVS
from ltlx.envs.history import history_length, with_history


def gym_id_of(env: str) -> str:
    """The gymnasium id of a catalog short name (zones, toy, ...); a gymnasium id passes through."""
    return ENVS[env].gym_id if env in ENVS else env


def make_vector_env(
    env: str, num_envs: int, kwargs: Mapping[str, Any] | None = None, *, autoreset_mode: AutoresetMode = AutoresetMode.NEXT_STEP
) -> VectorEnv[Any, Any, Any]:
    """`num_envs` copies of `env` (catalog name or gymnasium id) built with `kwargs`."""
    gym_id, kw = gym_id_of(env), dict(kwargs or {})
    history = history_length(kw, gym_id)
    if history == 1 and gym.spec(gym_id).vector_entry_point is not None:
        return gym.make_vec(gym_id, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode=autoreset_mode, **kw)
    return gym.vector.SyncVectorEnv([lambda: with_history(gym.make(gym_id, **kw), history) for _ in range(num_envs)], autoreset_mode=autoreset_mode)
