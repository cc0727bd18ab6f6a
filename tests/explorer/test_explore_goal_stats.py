"""Goal statistics and sampling probabilities on hand-made label sequences."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.goal_stats import GoalTracker, goal_text, single_literal_goals
from ltlx.explorer.hypotheses import sampling_probabilities
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
A, NOT_A, B, C = Goal.of(reach={"a": True}), Goal.of(reach={"a": False}), Goal.of(reach={"b": True}), Goal.of(reach={"c": True})


def labels(*rows: str) -> np.ndarray:
    return np.array([[p in row for p in "abc"] for row in rows], dtype=bool)


def test_tracks_every_single_literal_goal_of_the_goal_space() -> None:
    assert len(GoalTracker(LAYOUT)) == 12
    small = GoalTracker(GoalLayout(("a", "b", "c"), GoalSpace.REACH_MAINTAIN_NEG))
    assert small.goals == [Goal.of(reach={"a": True}), Goal.of(maintain={"a": False})] + single_literal_goals(small.layout)[2:]


def test_onset_counts_novelty_and_step_counts() -> None:
    seq = labels("", "a", "a", "", "a", "ab")
    onset, step = GoalTracker(LAYOUT, count_mode="onset"), GoalTracker(LAYOUT, count_mode="step")
    for t in (onset, step):
        t.observe(seq[:1], None)  # first state of an episode
        t.observe(seq[1:], seq[:-1])
    a, b = onset.index(A), onset.index(B)
    assert onset.counts[a] == 2 and step.counts[a] == 4  # a became true twice, held in 4 states
    assert onset.counts[b] == 1 and onset.counts[onset.index(C)] == 0
    assert onset.counts[onset.index(NOT_A)] == 2  # true in the first state (counts), and again at step 3
    np.testing.assert_allclose(onset.novelty()[[a, b]], [0.5, 1.0])
    assert onset.novelty()[onset.index(C)] == 1.0  # N = 0: novelty 1 (and unobserved)
    assert onset.condition_observed(Goal.of(reach={"a": True, "b": True}))
    assert not onset.condition_observed(Goal.of(reach={"a": True, "c": True}))
    np.testing.assert_allclose(onset.fraction_holding()[a], 4 / 6)


def test_pursuit_credit_goes_to_sub_goals_with_their_own_outcome() -> None:
    t = GoalTracker(LAYOUT)
    pursued = Goal.of(reach={"a": True}, maintain={"b": False})
    # b breaks the maintain literal before a is reached: the pursued goal fails, reach(a) alone succeeds.
    t.record_pursuit(pursued, labels("", "b", "a"), extrinsic_return=1.0)
    t.record_pursuit(pursued, labels("", ""), extrinsic_return=0.0)
    ra, mb = t.index(A), t.index(Goal.of(maintain={"b": False}))
    assert list(t.recent[ra]) == [1, 0] and list(t.recent[mb]) == [0, 1]  # maintain: held throughout?
    assert t.pursuits[t.index(B)] == 0  # reach(b) is not part of the pursued goal
    np.testing.assert_allclose(t.mean_reward()[ra], 0.5)
    np.testing.assert_allclose(t.success_rate()[ra], 0.5)
    assert np.isnan(t.success_rate()[t.index(B)])
    np.testing.assert_allclose(t.utility()[ra], 0.5 + 1.0)  # R + novel with N = 0


def test_success_window_keeps_recent_outcomes() -> None:
    t = GoalTracker(LAYOUT, success_window=3)
    for row in ("a", "", "", "a", "a"):
        t.record_pursuit(A, labels(row), 0.0)
    assert t.recent[t.index(A)] == [0, 1, 1] and t.pursuits[t.index(A)] == 5


def test_sampling_probabilities_are_proportional_to_utility() -> None:
    np.testing.assert_allclose(sampling_probabilities(np.array([1.0, 3.0, 0.0])), [0.25, 0.75, 0.0])
    np.testing.assert_allclose(sampling_probabilities(np.array([-1.0, 1.0])), [0.0, 1.0])
    np.testing.assert_allclose(sampling_probabilities(np.zeros(4)), np.full(4, 0.25))


def test_state_round_trip_and_goal_text_quotes_operator_names() -> None:
    t = GoalTracker(LAYOUT)
    t.add(Goal.of(reach={"a": True, "b": False}))
    seq = labels("a", "b")
    t.observe(seq, None)
    t.record_pursuit(A, seq, 2.0)
    u = GoalTracker(LAYOUT)
    u.load_state_dict(t.state_dict())
    assert u.goals == t.goals and u.recombined == t.recombined and u.pattern_counts == t.pattern_counts
    np.testing.assert_array_equal(u.counts, t.counts)
    assert goal_text(Goal.of(reach={"W": True, "j": False})) == '"W" & !j'
    with pytest.raises(ValueError):
        GoalTracker(GoalLayout(("a",), GoalSpace.REACH)).add(Goal.of(maintain={"a": False}))
