"""Reference methods that need no training: `random` and `oracle` (toy grid).

Both are real `TaskPolicy`s, evaluated with `ltlx eval --method random|oracle`, and give the
lower and upper reference rows of comparison tables.

- `RandomPolicy`: uniform samples of the env's action space (seeded; `seed_eval` reseeds).
- `OraclePolicy` (toy grid `ltlx/Toy-v0`, symbolic observations): plans over the task graph with
  a `Pursuit` whose edge weights are exact shortest-path lengths on the grid, read off the
  observation (agent position and proposition offsets) and the env's own moves (`toy_transitions`),
  and moves along a shortest path that
  satisfies the current goal's maintain literals. It is what a perfect low-level policy with
  perfect values would do, so its success rate bounds what a learned method can reach.
"""

from __future__ import annotations

import math
from collections import deque

import gymnasium as gym
import numpy as np

from ltlx.envs.catalog import ENVS
from ltlx.envs.toy import ToyGridEnv
from ltlx.explorer.pursuit import Pursuit
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge

__all__ = ["OraclePolicy", "RandomPolicy", "toy_transitions"]

Cell = tuple[int, int]


def toy_transitions(size: int) -> dict[tuple[Cell, int], Cell]:
    """(cell, action) → next cell of the toy grid, read off the env itself (one scratch step per
    pair), so the oracle follows whatever the env's moves are (walls or wrap-around)."""
    env = ToyGridEnv(size=size)
    env.reset(seed=0)
    table: dict[tuple[Cell, int], Cell] = {}
    for x in range(size):
        for y in range(size):
            for action in range(int(env.action_space.n)):
                env.pos = np.array([x + 0.5, y + 0.5])
                env.step(action)
                table[((x, y), action)] = (int(math.floor(env.pos[0])), int(math.floor(env.pos[1])))
    env.close()
    return table


class RandomPolicy:
    """Uniformly random actions, ignoring the task: the floor of every comparison."""

    method = "random"

    def __init__(self, action_space: gym.Space, *, seed: int = 0) -> None:
        self.action_space = action_space
        self.seed = seed
        self.run = "random"
        self.env_step = 0
        self.action_space.seed(seed)

    def seed_eval(self, seed: int) -> None:
        self.action_space.seed(seed)

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: np.ndarray) -> None:
        """Nothing to remember: the task does not change what a random policy does."""

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        return np.stack([np.asarray(self.action_space.sample()) for _ in range(len(obs))])


class _GridView:
    """The toy grid as seen in one symbolic observation: agent cell and proposition cells."""

    def __init__(self, obs: np.ndarray, size: int, propositions: tuple[str, ...], moves: dict[tuple[Cell, int], Cell]) -> None:
        pos = obs[:2].astype(np.float64) * size
        self.moves = moves
        self.actions = range(len(moves) // (size * size))
        self.agent = (int(math.floor(pos[0])) % size, int(math.floor(pos[1])) % size)
        # Offsets are (cell centre − agent) / size, possibly the wrapped (shortest) displacement.
        offsets = obs[2:].astype(np.float64).reshape(len(propositions), 2) * size
        self.cells = {
            p: (int(math.floor(pos[0] + off[0])) % size, int(math.floor(pos[1] + off[1])) % size)
            for p, off in zip(propositions, offsets, strict=True)
        }

    def label(self, cell: Cell) -> frozenset[str]:
        return frozenset(p for p, c in self.cells.items() if c == cell)

    def move(self, cell: Cell, action: int) -> Cell:
        return self.moves[(cell, action)]

    def plan(self, goal: Goal) -> tuple[float, int]:
        """(steps to satisfy `goal`, first action) along a shortest path entering only cells
        where the maintain literals hold; (inf, 0) if no such path exists."""

        def holds(cell: tuple[int, int], literals: tuple[tuple[str, bool], ...]) -> bool:
            label = self.label(cell)
            return all((p in label) == v for p, v in literals)

        best: tuple[float, int] = (math.inf, 0)
        for action in self.actions:
            first = self.move(self.agent, action)
            if not holds(first, goal.maintain):
                continue
            # Breadth-first search from the cell the first move reaches (the agent's own cell if the
            # move bumps into a wall: that re-reads the current label).
            dist = {first: 1}
            frontier = deque([first])
            found = math.inf
            while frontier:
                cell = frontier.popleft()
                if holds(cell, goal.reach):
                    found = dist[cell]
                    break
                for a in self.actions:
                    nxt = self.move(cell, a)
                    if nxt not in dist and holds(nxt, goal.maintain):
                        dist[nxt] = dist[cell] + 1
                        frontier.append(nxt)
            if found < best[0]:
                best = (found, action)
        return best


class OraclePolicy:
    """Scripted optimal-ish solver of toy-grid tasks (see the module docstring)."""

    method = "oracle"

    def __init__(self, *, size: int = 5, seed: int = 0) -> None:
        self.size = size
        self.seed = seed
        self.run = "oracle"
        self.env_step = 0
        self.propositions = ENVS["toy"].propositions
        self.labels = LabelCodec(self.propositions)
        self._moves = toy_transitions(size)
        self._pursuits: dict[int, Pursuit] = {}
        self._fresh: dict[int, bool] = {}

    def _weigh(self, view: _GridView):  # type: ignore[no-untyped-def]
        def weigh(edge: TaskEdge, goal: Goal) -> float:
            return view.plan(goal)[0]

        return weigh

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: np.ndarray) -> None:
        view = _GridView(np.asarray(obs_i), self.size, self.propositions, self._moves)
        pursuit = Pursuit(compiled, edge_step_budget=4 * self.size * self.size)
        pursuit.reset(self.labels.names(label_i), self._weigh(view))
        self._pursuits[i] = pursuit
        self._fresh[i] = True

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = np.zeros(len(obs), dtype=np.int64)
        for i, pursuit in self._pursuits.items():
            view = _GridView(np.asarray(obs[i]), self.size, self.propositions, self._moves)
            if self._fresh[i]:
                self._fresh[i] = False  # reset() already read this state's label
            elif pursuit.plan is not None and pursuit.plan.steps:
                pursuit.step(self.labels.names(labels[i]), self._weigh(view))
            _, goal = pursuit.current
            if goal is not None:
                actions[i] = view.plan(goal)[1]
        return actions
