"""benchmarks/replay_goals.py: time and success per collected goal, read from a replay buffer's stored segments."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from ltlx.agents.config import DQNConfig
from ltlx.buffers.config import ReplayConfig
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, goal_reward
from tests.repo_scripts import load_script

replay_goals = load_script("benchmarks/replay_goals.py")

LAYOUT = GoalLayout(("a", "b"), GoalSpace.FULL)
REACH_A = Goal.of(reach={"a": True})
REACH_A_KEEP_B = Goal.of(reach={"a": True}, maintain={"b": False})
REACH_B = Goal.of(reach={"b": True})


def _buffer_data(segments: list[tuple[Goal, list[set[str]]]], starts: list[set[str]] | None = None) -> dict[str, np.ndarray]:
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(), action_dtype=np.int64, layout=LAYOUT,
        reward_fn=functools.partial(goal_reward, layout=LAYOUT), config=ReplayConfig(capacity=100),
    )  # fmt: skip
    for k, (goal, labels) in enumerate(segments):
        n = len(labels)
        start = set() if starts is None else starts[k]
        buffer.add_segment(
            obs=np.zeros((n, 1), np.float32), actions=np.zeros(n, np.int64), next_obs=np.zeros((n, 1), np.float32),
            labels=np.array([[p in lab for p in LAYOUT.propositions] for lab in labels]),
            start_label=np.array([p in start for p in LAYOUT.propositions]),
            goal=LAYOUT.encode(goal), env_terminated=False,
        )  # fmt: skip
    return {k: v.numpy() for k, v in buffer.state_dict()["data"].items()}


def test_segments_are_counted_under_their_collected_goal_with_their_outcome() -> None:
    data = _buffer_data([
        (REACH_A, [set(), set(), {"a"}]),  # reached at its third step
        (REACH_A, [set(), set(), set(), set()]),  # not reached
        (REACH_A_KEEP_B, [{"b"}]),  # maintain broken: R = -1, not a success
        (REACH_B, [{"b"}]),
    ])  # fmt: skip
    rows = {r["goal"]: r for r in replay_goals.segment_goals(data, LAYOUT)}
    assert set(rows) == {str(REACH_A), str(REACH_A_KEEP_B), str(REACH_B)}
    a = rows[str(REACH_A)]
    assert (a["segments"], a["steps"], a["success_rate"], a["mean_length"]) == (2, 7, 0.5, 3.5)
    assert a["share"] == pytest.approx(7 / 9)
    assert rows[str(REACH_A_KEEP_B)]["success_rate"] == 0.0 and rows[str(REACH_B)]["success_rate"] == 1.0
    assert [r["goal"] for r in replay_goals.segment_goals(data, LAYOUT)][0] == str(REACH_A)  # most steps first


def test_from_counts_only_segments_begun_where_the_literals_held() -> None:
    segments = [
        (REACH_A, [{"b"}, {"a", "b"}]),  # begun with b: counted under --from b
        (REACH_A, [set(), set()]),  # begun without b (b never held before it)
        (REACH_B, [{"a"}]),  # begun with a only
    ]
    data = _buffer_data(segments, starts=[{"b"}, set(), {"a"}])
    b = replay_goals.parse_literal("b", LAYOUT.propositions)
    rows = replay_goals.segment_goals(data, LAYOUT, (b,))
    assert [(r["goal"], r["segments"], r["steps"], r["success_rate"], r["share"]) for r in rows] == [(str(REACH_A), 1, 2, 1.0, 1.0)]
    not_b = replay_goals.parse_literal("!b", LAYOUT.propositions)
    assert {r["goal"]: r["segments"] for r in replay_goals.segment_goals(data, LAYOUT, (not_b,))} == {str(REACH_A): 1, str(REACH_B): 1}
    a = replay_goals.parse_literal("a", LAYOUT.propositions)
    assert replay_goals.segment_goals(data, LAYOUT, (a, not_b))[0]["goal"] == str(REACH_B)
    with pytest.raises(SystemExit, match="unknown proposition 'c'"):
        replay_goals.parse_literal("!c", LAYOUT.propositions)


def test_clock_summary_counts_reach_parts_and_steps_before_the_floor() -> None:
    goals = np.stack([LAYOUT.encode(REACH_A), LAYOUT.encode(REACH_A_KEEP_B), LAYOUT.encode(REACH_B)])
    dqn = DQNConfig(eps_start=1.0, eps_end=0.0, eps_decay_steps=100)
    summary = replay_goals.clock_summary({"goals": goals, "steps": np.array([300, 50, 10])}, LAYOUT, dqn)
    assert summary["clocks"] == 3 and summary["reach_parts"] == 2 and summary["steps"] == 360
    assert summary["share_before_floor"] == pytest.approx((100 + 50 + 10) / 360)
    # ε(t) = 1 − t/100: a clock at n ≤ 100 took n steps at mean 1 − (n − 1)/200; past 100, ε = 0
    expected = 100 * (1 - 99 / 200) + 50 * (1 - 49 / 200) + 10 * (1 - 9 / 200)
    assert summary["mean_epsilon"] == pytest.approx(expected / 360)


def test_literal_summary_splits_one_target_into_its_variants() -> None:
    rows = [
        {"goal": "reach(b)", "segments": "4", "steps": "40", "success_rate": "0.5"},
        {"goal": "reach(a & b)", "segments": "2", "steps": "30", "success_rate": "0.0"},
        {"goal": "reach(b) ∧ maintain(!a)", "segments": "1", "steps": "10", "success_rate": "1.0"},
        {"goal": "reach(a)", "segments": "2", "steps": "20", "success_rate": "1.0"},
        {"goal": "reach(a) ∧ maintain(b)", "segments": "1", "steps": "0", "success_rate": "1.0"},  # b only kept
    ]
    assert replay_goals.reach_literals("reach(a & !b) ∧ maintain(c)") == ["a", "!b"]
    assert replay_goals.reach_literals("maintain(c)") == []
    s = replay_goals.literal_summary(rows, "b")
    assert s["all"]["goals"] == 3 and s["all"]["share"] == pytest.approx(0.8)
    assert s["all"]["segments"] == 7 and s["all"]["success"] == pytest.approx(3 / 7)
    assert (s["alone"]["goals"], s["alone"]["success"]) == (1, pytest.approx(0.5))
    assert (s["conjunctions"]["goals"], s["conjunctions"]["share"]) == (1, pytest.approx(0.3))
    assert (s["constrained"]["goals"], s["constrained"]["success"]) == (1, pytest.approx(1.0))
    assert replay_goals.literal_summary(rows, "!b")["all"]["goals"] == 0  # a negated literal is another literal
