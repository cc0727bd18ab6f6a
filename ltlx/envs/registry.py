"""Registers ltlx's environments with gymnasium from one table, on import.

Every module that builds an env by id imports this one (`import ltlx.envs.registry  # noqa: F401`).
Entry points are strings, so registering imports neither MuJoCo nor minigrid; `gymnasium.make`
imports the module only when the env is built.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym


@dataclass(frozen=True, slots=True)
class EnvSpecRow:
    gym_id: str
    entry_point: str
    vector_entry_point: str | None = None
    max_episode_steps: int | None = None
    kwargs: dict[str, object] = field(default_factory=dict)


SPECS: tuple[EnvSpecRow, ...] = (
    EnvSpecRow(
        gym_id="ltlx/Zones-v0",
        entry_point="ltlx.envs.zones.env:ZoneEnv",
        vector_entry_point="ltlx.envs.zones.vector:ZoneVectorEnv",
        max_episode_steps=1000,
    ),
    EnvSpecRow(
        gym_id="ltlx/ZonesDeepLTL-v0",
        entry_point="ltlx.envs.zones.env:ZoneEnv",
        vector_entry_point="ltlx.envs.zones.vector:ZoneVectorEnv",
        max_episode_steps=1000,
        kwargs={"variant": "deepltl"},
    ),
    EnvSpecRow(
        gym_id="ltlx/MiniGrid-TwoKeysTwoDoors-v0",
        entry_point="ltlx.envs.minigrid.two_keys:TwoKeysTwoDoorsEnv",
    ),
    EnvSpecRow(gym_id="ltlx/Toy-v0", entry_point="ltlx.envs.toy:ToyGridEnv", max_episode_steps=50),
    EnvSpecRow(gym_id="ltlx/ToyContinuous-v0", entry_point="ltlx.envs.toy:ToyContinuousEnv", max_episode_steps=50),
)


def register_envs() -> None:
    """Register every row of SPECS that gymnasium does not know yet (idempotent)."""
    for row in SPECS:
        if row.gym_id in gym.registry:
            continue
        gym.register(
            id=row.gym_id,
            entry_point=row.entry_point,
            vector_entry_point=row.vector_entry_point,
            max_episode_steps=row.max_episode_steps,
            kwargs=dict(row.kwargs),
        )


register_envs()
