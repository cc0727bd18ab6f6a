"""An explorer on the toy grid (propositions a, b, c) that has seen a given run of labels: the
setting the explorer's unit tests start from."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
import torch

import ltlx.envs.registry  # noqa: F401  (registers the toy ids)
from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.taskgraph.goals import GoalLayout, GoalSpace

PROPS = ("a", "b", "c")
LAYOUT = GoalLayout(PROPS, GoalSpace.FULL)


def label(*true: str) -> np.ndarray:
    """bool (3,): the label in which exactly `true` hold."""
    return np.array([p in true for p in PROPS])


def labels(*rows: tuple[str, ...]) -> np.ndarray:
    """bool (T, 3): one `label` per row."""
    return np.stack([label(*row) for row in rows])


def toy_explorer(config: ExplorerConfig, seen: np.ndarray, *, templates: Sequence[str] = ("sequence-1",)) -> tuple[Explorer, tuple[int, ...]]:
    """(explorer, observation shape): an explorer over a small untrained DQN (torch seeded, so
    its values are the same whatever ran before) that has observed the states labelled
    `seen[1:]`, each reached from the one before it. Not yet refreshed: a test may record
    pursuits first."""
    env = gym.make("ltlx/Toy-v0")
    shape = env.observation_space.shape
    env.close()
    assert shape is not None
    torch.manual_seed(0)
    agent = make_dqn(shape, LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    ex = Explorer(config=config, layout=LAYOUT, templates=tuple(templates), agent=agent, actions=ActionSpec(num_actions=4))
    ex.observe(np.zeros((len(seen) - 1, *shape), dtype=np.float32), seen[1:], seen[:-1], np.random.default_rng(0))
    return ex, shape
