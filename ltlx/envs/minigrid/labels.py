"""The labeller: which of the MiniGrid propositions hold in the env's current state.

MiniGrid's `step` returns an empty `info` dict and gymnasium 1.x wrappers do not forward
attributes, so the label is computed from the *unwrapped* env's state and attached to `info` by
the env itself. Keeping it a pure function of that state (no history, no counters) lets the
solver, tests and relabelling code compute the same label from any state without stepping.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from minigrid.core.grid import Grid
from minigrid.core.world_object import Door, WorldObj

from ltlx.envs.catalog import ENVS

PROPOSITIONS: tuple[str, ...] = ENVS["minigrid"].propositions
"""Sorted proposition names; the catalog is the single source of truth."""

_COLOURS = ("red", "green")
_FACING: dict[tuple[str, str], str] = {
    (kind, colour): f"facing_{colour}_{kind}" for kind in ("key", "door") for colour in _COLOURS
}
_HOLDING: dict[str, str] = {colour: f"holding_{colour}_key" for colour in _COLOURS}


class TwoKeysState(Protocol):
    """What the labeller reads: the unwrapped `TwoKeysTwoDoorsEnv` satisfies it."""

    grid: Grid
    carrying: WorldObj | None
    red_door: Door
    green_door: Door

    @property
    def front_pos(self) -> np.ndarray: ...


def label(state: TwoKeysState) -> tuple[str, ...]:
    """The sorted tuple of true propositions.

    * `facing_<colour>_<key|door>` / `facing_wall`: the object in the cell in front of the agent
      (a door counts whether it is locked, closed or open);
    * `holding_<colour>_key`: the carried object;
    * `<colour>_door_unlocked`: the door's `is_locked` is False (an unlocked door may be open or
      closed; unlocking with the key also opens it).
    """
    true: list[str] = []
    front = state.grid.get(*state.front_pos)
    if front is not None:
        if front.type == "wall":
            true.append("facing_wall")
        else:
            name = _FACING.get((front.type, front.color))
            if name is not None:
                true.append(name)
    carried = state.carrying
    if carried is not None and carried.type == "key" and carried.color in _HOLDING:
        true.append(_HOLDING[carried.color])
    if not state.red_door.is_locked:
        true.append("red_door_unlocked")
    if not state.green_door.is_locked:
        true.append("green_door_unlocked")
    true.sort()
    return tuple(true)
