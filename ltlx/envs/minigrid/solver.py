"""A scripted solver: A* over the symbolic state of `TwoKeysTwoDoorsEnv`, optimal in steps.

Tests use it to prove every sampled layout solvable within `max_steps` and to produce label traces
that the compiled task automaton must accept; the benchmark uses it for the distribution of
optimal episode lengths. It needs no minigrid objects while searching: the state is a small tuple
and `successor` re-implements the dynamics on it, which `tests/envs/test_minigrid_solver.py`
checks step by step against the env.

The state is `SymbolicState(pos, dir, red_key, green_key, red_door, green_door, held)`:
cells as `(x, y)`, a key's cell or `CARRIED`, a door as MiniGrid encodes it (0 open, 1 closed,
2 locked), and `held` the colours picked up so far (which the task formula needs: F holding_*).
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass
from typing import NamedTuple

from minigrid.core.world_object import Door, Key, Wall

from ltlx.envs.minigrid.actions import Action

CARRIED = (-1, -1)
"""Position of a key that is in the agent's hand (MiniGrid's `cur_pos` for carried objects)."""
OPEN, CLOSED, LOCKED = 0, 1, 2
_DIR_VEC = ((1, 0), (0, 1), (-1, 0), (0, -1))

Cell = tuple[int, int]


class SymbolicState(NamedTuple):
    pos: Cell
    dir: int
    red_key: Cell
    green_key: Cell
    red_door: int
    green_door: int
    held: frozenset[str]


@dataclass(frozen=True, slots=True)
class StaticLayout:
    """What never changes during an episode: the walls and where the two doors stand."""

    walls: frozenset[Cell]
    red_door: Cell
    green_door: Cell


def read_state(env: object) -> tuple[StaticLayout, SymbolicState]:
    """Read the solver's state from a `TwoKeysTwoDoorsEnv` (wrapped or not)."""
    base = getattr(env, "unwrapped", env)
    modelled = (base.red_door, base.green_door, base.red_key, base.green_key)
    walls = set()
    for x in range(base.grid.width):
        for y in range(base.grid.height):
            obj = base.grid.get(x, y)
            if isinstance(obj, Wall):
                walls.add((x, y))
            elif obj is not None and all(obj is not o for o in modelled):
                raise ValueError(f"unexpected {obj.type} at {(x, y)}: the solver models walls, keys and doors only")
    carried = base.carrying
    if carried is not None and not isinstance(carried, Key):
        raise ValueError(f"the solver models carried keys only, not {carried.type}")

    def key_pos(key: Key) -> Cell:
        return CARRIED if carried is key else (int(key.cur_pos[0]), int(key.cur_pos[1]))

    def door_state(door: Door) -> int:
        return int(door.encode()[2])

    layout = StaticLayout(
        walls=frozenset(walls),
        red_door=(int(base.red_door.cur_pos[0]), int(base.red_door.cur_pos[1])),
        green_door=(int(base.green_door.cur_pos[0]), int(base.green_door.cur_pos[1])),
    )
    state = SymbolicState(
        pos=(int(base.agent_pos[0]), int(base.agent_pos[1])),
        dir=int(base.agent_dir),
        red_key=key_pos(base.red_key),
        green_key=key_pos(base.green_key),
        red_door=door_state(base.red_door),
        green_door=door_state(base.green_door),
        held=frozenset(base.held_colours),
    )
    return layout, state


def _free(layout: StaticLayout, s: SymbolicState, cell: Cell) -> bool:
    """Whether the agent may stand on `cell`: not a wall, key or shut door."""
    if cell in layout.walls or cell == s.red_key or cell == s.green_key:
        return False
    if cell == layout.red_door:
        return s.red_door == OPEN
    if cell == layout.green_door:
        return s.green_door == OPEN
    return True


def successor(layout: StaticLayout, s: SymbolicState, action: Action) -> SymbolicState:
    """The state after `action`, with the same semantics as the env's `step`."""
    x, y = s.pos
    dx, dy = _DIR_VEC[s.dir]
    front = (x + dx, y + dy)
    if action is Action.TURN_LEFT:
        return s._replace(dir=(s.dir - 1) % 4)
    if action is Action.TURN_RIGHT:
        return s._replace(dir=(s.dir + 1) % 4)
    if action is Action.FORWARD:
        return s._replace(pos=front) if _free(layout, s, front) else s
    if action is Action.BACKWARD:
        back = (x - dx, y - dy)
        return s._replace(pos=back) if _free(layout, s, back) else s
    carrying_nothing = s.red_key != CARRIED and s.green_key != CARRIED
    if action is Action.PICKUP:
        if carrying_nothing and front == s.red_key:
            return s._replace(red_key=CARRIED, held=s.held | {"red"})
        if carrying_nothing and front == s.green_key:
            return s._replace(green_key=CARRIED, held=s.held | {"green"})
        return s
    if action is Action.DROP:
        empty = (
            front not in layout.walls
            and front not in (layout.red_door, layout.green_door, s.red_key, s.green_key)
        )
        if empty and s.red_key == CARRIED:
            return s._replace(red_key=front)
        if empty and s.green_key == CARRIED:
            return s._replace(green_key=front)
        return s
    if action is Action.TOGGLE:
        if front == layout.red_door:
            return s._replace(red_door=_toggled(s.red_door, s.red_key == CARRIED))
        if front == layout.green_door:
            return s._replace(green_door=_toggled(s.green_door, s.green_key == CARRIED))
        return s
    raise ValueError(f"unknown action {action!r}")


def _toggled(door: int, has_matching_key: bool) -> int:
    if door == LOCKED:
        return OPEN if has_matching_key else LOCKED
    return CLOSED if door == OPEN else OPEN


def is_solved(s: SymbolicState) -> bool:
    """The task formula's condition: both keys held at some point, both doors unlocked."""
    return len(s.held) == 2 and s.red_door != LOCKED and s.green_door != LOCKED


def _dist(a: Cell, b: Cell) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def heuristic(layout: StaticLayout, s: SymbolicState) -> int:
    """An admissible lower bound on the remaining steps (non-move actions + moves).

    Non-move actions: one toggle per locked door, one pickup per key that must still come into the
    hand, and one drop if the hand must still change from one key to the other. Moves: each move
    changes the Manhattan distance to any cell by at most one, so the longest chain of cells the
    agent must still visit in order (next to a key to pick it up, next to its door to toggle it,
    through the red door cell to get from the left room to the green door) bounds the moves.
    """
    rd, gd = layout.red_door, layout.green_door
    # Colours that must (still or again) be in the hand: never held yet, or their door still locked.
    need = [c for c, door in (("red", s.red_door), ("green", s.green_door)) if c not in s.held or door == LOCKED]
    carrying = "red" if s.red_key == CARRIED else "green" if s.green_key == CARRIED else None
    pickups = sum(1 for c in need if c != carrying)
    drops = 1 if len(need) == 2 or (carrying is not None and any(c != carrying for c in need)) else 0
    toggles = (s.red_door == LOCKED) + (s.green_door == LOCKED)

    a = s.pos
    moves = 0
    left_of_red_wall = a[0] < rd[0]
    if s.green_door == LOCKED:
        moves = max(moves, _dist(a, gd) - 1)
        if s.green_key != CARRIED:
            moves = max(moves, max(_dist(a, s.green_key) - 1, 0) + max(_dist(s.green_key, gd) - 2, 0))
        if s.red_door == LOCKED and left_of_red_wall:
            moves = max(moves, _dist(a, rd) + _dist(rd, gd) - 1)
    if s.red_door == LOCKED:
        moves = max(moves, _dist(a, rd) - 1)
        if s.red_key != CARRIED:
            via_key = max(_dist(a, s.red_key) - 1, 0) + max(_dist(s.red_key, rd) - 2, 0)
            if s.green_door == LOCKED and left_of_red_wall:
                via_key += _dist(rd, gd)
            moves = max(moves, via_key)
    for colour, key in (("red", s.red_key), ("green", s.green_key)):
        if colour not in s.held:
            moves = max(moves, _dist(a, key) - 1)
    return pickups + drops + toggles + moves


def solve_state(
    layout: StaticLayout, start: SymbolicState, *, max_expansions: int = 2_000_000
) -> list[Action]:
    """A shortest action list from `start` to a solved state (A*, re-opening states).

    The heuristic is admissible but not consistent (dropping a key can lower it by two), so a state
    is expanded again whenever a shorter path to it turns up; the first solved state popped is then
    optimal. Raises RuntimeError if no plan exists within `max_expansions` expansions.
    """
    tie = itertools.count()
    best_g: dict[SymbolicState, int] = {start: 0}
    parent: dict[SymbolicState, tuple[SymbolicState, Action]] = {}
    frontier = [(heuristic(layout, start), 0, next(tie), start)]  # (f, -g, tie, state)
    expansions = 0
    actions = tuple(Action)
    while frontier:
        _, neg_g, _, s = heapq.heappop(frontier)
        g = -neg_g
        if g > best_g[s]:
            continue
        if is_solved(s):
            plan: list[Action] = []
            while s in parent:
                s, act = parent[s]
                plan.append(act)
            return plan[::-1]
        expansions += 1
        if expansions > max_expansions:
            break
        for act in actions:
            t = successor(layout, s, act)
            if t == s:
                continue
            if g + 1 < best_g.get(t, 1 << 30):
                best_g[t] = g + 1
                parent[t] = (s, act)
                # -g as the secondary key prefers deeper nodes among equal f: fewer expansions.
                heapq.heappush(frontier, (g + 1 + heuristic(layout, t), -(g + 1), next(tie), t))
    raise RuntimeError(f"no plan found ({expansions} states expanded)")


def solve(env: object, *, max_expansions: int = 2_000_000) -> list[Action]:
    """A shortest action list that completes the task from the env's current state."""
    layout, state = read_state(env)
    return solve_state(layout, state, max_expansions=max_expansions)
