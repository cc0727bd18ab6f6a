"""`lspi.min_positives`: a goal the fit's sample never reached is left unjudged, through the explorer."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.buffers.config import ReplayConfig
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.explorer.config import ExplorerConfig, LspiConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, goal_reward

pytestmark = pytest.mark.spot
PROPS = ("a", "b")
LAYOUT = GoalLayout(PROPS, GoalSpace.FULL)
REACH_A, REACH_B = Goal.of(reach={"a": True}), Goal.of(reach={"b": True})


def _label(*true: str) -> np.ndarray:
    return np.array([p in true for p in PROPS])


def _explorer(min_positives: int) -> Explorer:
    agent = make_dqn((4,), LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    config = ExplorerConfig(lspi=LspiConfig(samples=200, min_positives=min_positives))
    return Explorer(config=config, layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(num_actions=4))


def _fitted(min_positives: int) -> Explorer:
    """b was reached once, in a transition the replay no longer holds; a is reached every fourth step."""
    rng = np.random.default_rng(0)
    ex = _explorer(min_positives)
    seen = np.stack([_label(), _label("b"), _label(), _label("a")])
    ex.observe(np.zeros((3, 4), dtype=np.float32), seen[1:], seen[:-1], rng)
    buffer = SegmentReplayBuffer(
        obs_shape=(4,), obs_dtype=np.float32, action_shape=(), action_dtype=np.int64, layout=LAYOUT,
        reward_fn=functools.partial(goal_reward, layout=LAYOUT), config=ReplayConfig(capacity=1_000),
    )  # fmt: skip
    labels = np.stack([_label("a") if t % 4 == 3 else _label() for t in range(40)])
    obs = rng.normal(size=(41, 4)).astype(np.float32)
    buffer.add_segment(
        obs=obs[:-1], actions=rng.integers(0, 4, size=40), next_obs=obs[1:], labels=labels, start_label=_label(),
        goal=LAYOUT.encode(REACH_A), env_terminated=False,
    )  # fmt: skip
    ex.fit_gvfs(10, buffer, rng)
    ex.refresh(10)
    return ex


def test_the_fit_counts_positive_examples_and_leaves_an_unsampled_goal_unjudged() -> None:
    paper = _fitted(0)
    assert paper.summary is not None
    assert paper.summary.positives[REACH_B] == 0 and paper.summary.positives[REACH_A] > 20  # ~1 in 4 of 200
    assert paper.verdicts[REACH_B].reachable is False  # V_seek 0 everywhere: pruned as unreachable
    assert REACH_B not in [paper.tracker.goals[k] for k in paper.sampler.candidates(paper.tracker, paper.verdicts)]
    kept = _fitted(1)
    assert kept.verdicts[REACH_B].reachable is None and kept.verdicts[REACH_B].plausible
    assert REACH_B in [kept.tracker.goals[k] for k in kept.sampler.candidates(kept.tracker, kept.verdicts)]
    assert kept.verdicts[REACH_A].reachable is not None  # enough examples: judged by the fit


def test_the_counts_survive_a_checkpoint() -> None:
    ex = _fitted(1)
    restored = _explorer(1)
    restored.load_state_dict(ex.state_dict())
    assert restored.summary is not None and ex.summary is not None
    assert restored.summary.positives == ex.summary.positives
    assert restored.verdicts[REACH_B].plausible and restored.verdicts[REACH_B].reachable is None
