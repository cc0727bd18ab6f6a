"""The agent's view split by proposition: for each proposition, a map of the cells that hold the
object it names.

A goal-conditioned network that reads the symbolic view beside a multi-hot goal has to learn
"walk to the thing my goal names" once per object: what it learns for the red door teaches it
nothing about the green door, which in this task comes last and is seen least. With one map per
proposition, in the same place for every proposition, `agent.dqn.goal_inputs: propositions`
(`ltlx.agents.networks.PropositionRoles`) reads the maps by the role the goal gives each
proposition, so walking to the door of a reach literal is one skill for both colours. It is the
MiniGrid counterpart of ZoneEnv's lidar per zone colour, computed from the view alone: it shows
what the symbolic view shows, no more.

Blocks, in `PROPOSITIONS` order: a 7 × 7 map in the view's `[x, y]` order, then three bits that
say which relation to that object the proposition names (facing it, holding it, it unlocked).
Without them `facing_red_door` and `red_door_unlocked` would have the same block, and a network
reading blocks by role could not tell "stand in front of the door" from "open it".
* `facing_<c>_door`, `<c>_door_unlocked`: the cells showing the door of colour c, valued by its
  state plus one (1 open, 2 closed, 3 locked);
* `facing_<c>_key`, `holding_<c>_key`: the cells showing the key of colour c, 1 (the agent's own
  cell shows the key it carries);
* `facing_wall`: the wall cells, 1.
"""

from __future__ import annotations

import numpy as np
from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

from ltlx.envs.minigrid.labels import PROPOSITIONS

DOOR, KEY, WALL = OBJECT_TO_IDX["door"], OBJECT_TO_IDX["key"], OBJECT_TO_IDX["wall"]
VIEW_CELLS = 49
"""Cells of the 7 × 7 view: the width of each proposition's map."""
RELATIONS = ("facing", "holding", "unlocked")
"""The relations a proposition names, one bit each after its map."""
BLOCK_WIDTH = VIEW_CELLS + len(RELATIONS)
MAP_HIGH = 3
"""Largest value in a map: a locked door (state 2, plus one)."""


def _object_of(prop: str) -> tuple[int, int | None]:
    """The (object index, colour index or None) a proposition names."""
    if prop == "facing_wall":
        return WALL, None
    colour = next(c for c in ("red", "green") if f"{c}_" in prop)
    kind = DOOR if "door" in prop else KEY
    return kind, COLOR_TO_IDX[colour]


def _relation_of(prop: str) -> int:
    return next(k for k, r in enumerate(RELATIONS) if r in prop)


OBJECTS: tuple[tuple[int, int | None], ...] = tuple(_object_of(p) for p in PROPOSITIONS)
"""Per proposition, in `PROPOSITIONS` order, the object its map shows."""
_RELATION_BITS = np.zeros((len(PROPOSITIONS), len(RELATIONS)), dtype=np.uint8)
_RELATION_BITS[np.arange(len(PROPOSITIONS)), [_relation_of(p) for p in PROPOSITIONS]] = 1


def role_blocks(view: np.ndarray) -> np.ndarray:
    """uint8 (len(PROPOSITIONS) · BLOCK_WIDTH,): each proposition's map of a symbolic 7 × 7 × 3
    view and its relation bits, one proposition after another."""
    obj, colour, state = (view[..., k].reshape(-1) for k in range(3))
    maps = np.zeros((len(OBJECTS), VIEW_CELLS), dtype=np.uint8)
    for k, (kind, col) in enumerate(OBJECTS):
        at = obj == kind if col is None else (obj == kind) & (colour == col)
        maps[k, at] = state[at] + 1 if kind == DOOR else 1
    return np.concatenate([maps, _RELATION_BITS], axis=1).reshape(-1)


def role_observation(view: np.ndarray) -> np.ndarray:
    """The `roles` observation: the symbolic view flattened, then its `role_blocks`."""
    return np.concatenate([view.reshape(-1), role_blocks(view)])
