"""The two-keys-two-doors layout: three rooms in a 13×7 grid, and the rules for randomising it.

    x:  0 1 2 3 4 5 6 7 8 9 10 11 12
    y0  W W W W W W W W W W W  W  W
    y1  W . . . W . . . W . .  .  W
    ..  W  left  R  middle G  right W      R = locked red door at (4, red_door_y)
    y5  W . . . W . . . W . .  .  W      G = locked green door at (8, green_door_y)
    y6  W W W W W W W W W W W  W  W

The agent starts in the left room with the red key. The green key lies in the left room or the
middle room. Since the green door can only be reached through the red door and the inventory holds
one item, every solution picks up the red key, opens the red door, drops the red key, picks up the
green key and opens the green door. Keys never lie on the cell directly in front of a door, on
either side, so no key blocks a doorway at reset.

A layout is plain data, so a test, a fixed benchmark task or the paper-like reference layout can
be passed to the env (`layout=`) instead of being sampled from a seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WIDTH = 13
HEIGHT = 7
RED_WALL_X = 4
"""Column of the wall between the left and middle rooms; the red door is in it."""
GREEN_WALL_X = 8
"""Column of the wall between the middle and right rooms; the green door is in it."""
LEFT_ROOM_X = (1, 2, 3)
MIDDLE_ROOM_X = (5, 6, 7)
RIGHT_ROOM_X = (9, 10, 11)
ROOM_Y = (1, 2, 3, 4, 5)

Cell = tuple[int, int]


@dataclass(frozen=True, slots=True, kw_only=True)
class TwoKeysLayout:
    """Where the doors, keys and agent are at reset. Validated on construction."""

    red_door_y: int
    """Row of the locked red door in the wall x = 4."""
    green_door_y: int
    """Row of the locked green door in the wall x = 8."""
    red_key: Cell
    """Cell of the red key; in the left room."""
    green_key: Cell
    """Cell of the green key; in the left or middle room."""
    agent_pos: Cell
    """Start cell of the agent; in the left room, not on a key."""
    agent_dir: int
    """Start direction: 0 = +x (right), 1 = +y (down), 2 = −x (left), 3 = −y (up)."""

    def __post_init__(self) -> None:
        for name, y in (("red_door_y", self.red_door_y), ("green_door_y", self.green_door_y)):
            if y not in ROOM_Y:
                raise ValueError(f"{name}={y} must be one of {ROOM_Y}")
        _require_in(self.red_key, LEFT_ROOM_X, "red_key", "the left room")
        _require_in(self.green_key, LEFT_ROOM_X + MIDDLE_ROOM_X, "green_key", "the left or middle room")
        _require_in(self.agent_pos, LEFT_ROOM_X, "agent_pos", "the left room")
        if self.agent_dir not in (0, 1, 2, 3):
            raise ValueError(f"agent_dir={self.agent_dir} must be 0, 1, 2 or 3")
        if len({self.red_key, self.green_key, self.agent_pos}) != 3:
            raise ValueError("red_key, green_key and agent_pos must be three different cells")
        blocked = self.doorway_cells
        for name, cell in (("red_key", self.red_key), ("green_key", self.green_key)):
            if cell in blocked:
                raise ValueError(f"{name}={cell} lies in front of a door; doorways stay clear")

    @property
    def red_door(self) -> Cell:
        return (RED_WALL_X, self.red_door_y)

    @property
    def green_door(self) -> Cell:
        return (GREEN_WALL_X, self.green_door_y)

    @property
    def doorway_cells(self) -> frozenset[Cell]:
        """The room cells directly in front of each door (both sides), kept free of keys."""
        ry, gy = self.red_door_y, self.green_door_y
        return frozenset(
            {(RED_WALL_X - 1, ry), (RED_WALL_X + 1, ry), (GREEN_WALL_X - 1, gy), (GREEN_WALL_X + 1, gy)}
        )


def _require_in(cell: Cell, xs: tuple[int, ...], name: str, where: str) -> None:
    x, y = cell
    if x not in xs or y not in ROOM_Y:
        raise ValueError(f"{name}={cell} must be in {where} (x in {xs}, y in {ROOM_Y})")


REFERENCE_LAYOUT = TwoKeysLayout(
    red_door_y=3, green_door_y=3, red_key=(1, 1), green_key=(2, 5), agent_pos=(2, 3), agent_dir=0
)
"""The one fixed layout of the paper's Figure 4 rendering as the benchmark spec gives it: both keys
in the left room, both doors at mid-height."""

NAMED_LAYOUTS: dict[str, TwoKeysLayout] = {"reference": REFERENCE_LAYOUT}
"""Layouts a config can name (`env.kwargs: {layout: reference}`), since YAML holds no dataclasses."""


def named_layout(name: str) -> TwoKeysLayout:
    """The layout called `name`; ValueError naming the known ones otherwise."""
    if name not in NAMED_LAYOUTS:
        raise ValueError(f"unknown layout {name!r}; named layouts: {', '.join(sorted(NAMED_LAYOUTS))}")
    return NAMED_LAYOUTS[name]


def sample_layout(rng: np.random.Generator) -> TwoKeysLayout:
    """Draw a layout uniformly within the rules: door rows, then keys, then the agent.

    The green key's room (left or middle) is a fair coin, then its cell is uniform in that room;
    every other draw is uniform over the cells the rules allow.
    """
    red_door_y = int(rng.choice(ROOM_Y))
    green_door_y = int(rng.choice(ROOM_Y))
    doorways = {(RED_WALL_X - 1, red_door_y), (RED_WALL_X + 1, red_door_y), (GREEN_WALL_X - 1, green_door_y)}
    left = [(x, y) for x in LEFT_ROOM_X for y in ROOM_Y]
    middle = [(x, y) for x in MIDDLE_ROOM_X for y in ROOM_Y]
    red_key = _pick(rng, [c for c in left if c not in doorways])
    green_room = left if rng.random() < 0.5 else middle
    green_key = _pick(rng, [c for c in green_room if c not in doorways and c != red_key])
    agent_pos = _pick(rng, [c for c in left if c not in (red_key, green_key)])
    agent_dir = int(rng.integers(4))
    return TwoKeysLayout(
        red_door_y=red_door_y,
        green_door_y=green_door_y,
        red_key=red_key,
        green_key=green_key,
        agent_pos=agent_pos,
        agent_dir=agent_dir,
    )


def _pick(rng: np.random.Generator, cells: list[Cell]) -> Cell:
    return cells[int(rng.integers(len(cells)))]
