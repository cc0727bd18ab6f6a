"""Hindsight relabelling in the segment buffer: goals come from what happened, R from the injected function."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pytest

from ltlx.buffers.config import RelabelStrategy, ReplayConfig
from ltlx.buffers.relabel import hindsight_goals
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, goal_reward

PROPS = ("a", "b", "c", "d")


@dataclass
class Stored:
    """Ground truth kept by the test: the segment of each absolute index and its labels."""

    seg_of: list[tuple[int, int]]
    labels: list[frozenset[str]]
    terminated: list[bool]
    start_labels: list[frozenset[str]]
    """The label of each transition's start state s_i."""


def _collected_goal(space: GoalSpace) -> Goal:
    """The goal every stored segment was collected with: reach(a) ∧ maintain(!b) where the space allows it."""
    return Goal.of(reach={"a": True}, maintain={"b": False} if space.value in ("reach+maintain_neg", "full") else {})


def _fill(buffer: SegmentReplayBuffer, rng: np.random.Generator, segments: int, p_true: float = 0.25) -> Stored:
    truth = Stored([], [], [], [])
    layout = buffer.layout
    for _ in range(segments):
        length = int(rng.integers(1, 12))
        labels = rng.random((length, len(PROPS))) < p_true
        start = buffer.total
        # obs carries the absolute index so tests can tell which transition was sampled
        obs = np.arange(start, start + length, dtype=np.float32)[:, None]
        goal = layout.encode(_collected_goal(layout.space))
        terminated = bool(rng.random() < 0.3)
        start_label = rng.random(len(PROPS)) < p_true
        buffer.add_segment(
            obs=obs, actions=np.zeros((length, 1), np.float32), next_obs=obs + 0.5, labels=labels,
            start_label=start_label, goal=goal, env_terminated=terminated,
        )
        as_set = lambda row: frozenset(p for p, v in zip(PROPS, row, strict=True) if v)  # noqa: E731
        for t in range(length):
            truth.seg_of.append((start, start + length))
            truth.labels.append(as_set(labels[t]))
            truth.terminated.append(terminated and t == length - 1)
            truth.start_labels.append(as_set(start_label if t == 0 else labels[t - 1]))
    return truth


def _buffer(
    space: GoalSpace, strategy: RelabelStrategy, capacity: int = 10_000, ratio: float = 0.8, violations: bool = True,
    changed: bool = False, termination_reward: float = 0.0, reach_literals: int = 1, rarity: float = 0.0,
) -> SegmentReplayBuffer:
    layout = GoalLayout(PROPS, space)
    return SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(
            capacity=capacity, strategy=strategy, relabel_ratio=ratio, maintain_prob=0.5, hindsight_violations=violations,
            relabel_changed=changed, termination_reward=termination_reward, reach_literals=reach_literals,
            relabel_rarity=rarity,
        ),
    )


def _consistent_steps(goal: Goal, i: int, truth: Stored, backwards: bool, violations: bool = False) -> list[int]:
    """Steps j of i's segment where the goal's reach literals hold and its maintain literals held
    over i..j (or, with hindsight violations, at i's start state)."""
    start, end = truth.seg_of[i]
    found = []
    for j in range(start if backwards else i, end):
        reach_ok = all((p in truth.labels[j]) == v for p, v in goal.reach)
        if violations:
            maintain_ok = all((p in truth.start_labels[i]) == v for p, v in goal.maintain)
        else:
            window = range(i, j + 1) if j >= i else range(0)
            maintain_ok = all((p in truth.labels[k]) == v for k in window for p, v in goal.maintain)
        if reach_ok and maintain_ok and (j >= i or not goal.maintain):
            found.append(j)
    return found


@pytest.mark.parametrize("violations", [True, False])
@pytest.mark.parametrize("space", list(GoalSpace))
@pytest.mark.parametrize("strategy", [RelabelStrategy.FUTURE, RelabelStrategy.FINAL, RelabelStrategy.EPISODE])
def test_relabelled_goals_match_stored_labels_and_reward(space: GoalSpace, strategy: RelabelStrategy, violations: bool) -> None:
    rng = np.random.default_rng(0)
    buffer = _buffer(space, strategy, violations=violations)
    truth = _fill(buffer, rng, segments=200)
    layout = buffer.layout
    relabelled_seen = 0
    for _ in range(20):
        batch = buffer.sample(64, rng)
        for b in range(64):
            i = int(batch.index[b])
            assert batch.obs[b, 0] == i and batch.next_obs[b, 0] == i + 0.5
            goal = layout.decode(batch.goal[b])
            assert goal.fits(space)
            # R recomputed by hand on the stored label of the reached state
            expected = goal.reward(truth.labels[i])
            assert batch.reward[b] == expected
            assert bool(batch.terminal[b]) == (expected != 0 or truth.terminated[i])
            if batch.relabelled[b]:
                relabelled_seen += 1
                assert len(goal.reach) == 1
                steps = _consistent_steps(goal, i, truth, strategy is RelabelStrategy.EPISODE, violations)
                assert steps, f"hindsight goal {goal} was never achieved from step {i}"
                if not violations:
                    assert expected >= 0  # window-constant maintain literals are never violated
            else:
                assert goal == _collected_goal(space)
    assert relabelled_seen > 300


@pytest.mark.parametrize("space", [GoalSpace.FULL, GoalSpace.REACH_MAINTAIN_NEG])
def test_changed_only_relabelling_picks_literals_false_at_the_start_state(space: GoalSpace) -> None:
    rng = np.random.default_rng(3)
    buffer = _buffer(space, RelabelStrategy.FUTURE, ratio=1.0, changed=True)
    truth = _fill(buffer, rng, segments=200)
    batch = buffer.sample(4000, rng)
    layout = buffer.layout
    relabelled = np.flatnonzero(batch.relabelled)
    assert len(relabelled) > 1000
    for b in relabelled:
        i = int(batch.index[b])
        ((prop, value),) = layout.decode(batch.goal[b]).reach
        assert (prop in truth.start_labels[i]) != value  # the literal did not hold at s_i
        assert _consistent_steps(layout.decode(batch.goal[b]), i, truth, backwards=False, violations=True)
    # Without the option, reach(!p) goals that already held at s_i dominate the full space.
    plain = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, ratio=1.0)
    truth_plain = _fill(plain, np.random.default_rng(3), segments=200)
    batch_plain = plain.sample(4000, rng)
    held = sum(
        (p in truth_plain.start_labels[int(batch_plain.index[b])]) == v
        for b in np.flatnonzero(batch_plain.relabelled)
        for p, v in plain.layout.decode(batch_plain.goal[b]).reach
    )
    assert held > 0.5 * batch_plain.relabelled.sum()


@pytest.mark.parametrize("changed", [False, True])
def test_conjunctive_hindsight_goals_hold_together_at_an_achieved_step(changed: bool) -> None:
    rng = np.random.default_rng(11)
    buffer = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, ratio=1.0, changed=changed, reach_literals=3)
    truth = _fill(buffer, rng, segments=300, p_true=0.5)
    batch = buffer.sample(4000, rng)
    layout = buffer.layout
    sizes = []
    for b in np.flatnonzero(batch.relabelled):
        i = int(batch.index[b])
        goal = layout.decode(batch.goal[b])
        props = [p for p, _ in goal.reach]
        assert 1 <= len(props) <= 3 and len(set(props)) == len(props)
        assert not set(props) & {p for p, _ in goal.maintain}  # never a reach and a maintain literal on one proposition
        if changed:
            assert all((p in truth.start_labels[i]) != v for p, v in goal.reach)
        assert _consistent_steps(goal, i, truth, backwards=False, violations=True), f"{goal} never held from step {i}"
        assert batch.reward[b] == goal.reward(truth.labels[i])
        sizes.append(len(props))
    counts = np.bincount(sizes, minlength=4)
    assert counts[1] > 0 and counts[2] > 0 and counts[3] > 0


def _onsets_by_hand(truth: Stored) -> dict[tuple[str, bool], int]:
    counts = {(p, v): 0 for p in PROPS for v in (True, False)}
    for start, label in zip(truth.start_labels, truth.labels, strict=True):
        for p in PROPS:
            if (p in label) != (p in start):
                counts[(p, p in label)] += 1
    return counts


def test_literal_weights_count_what_transitions_brought_about_and_survive_a_checkpoint() -> None:
    buffer = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=60, changed=True, rarity=0.5)
    truth = _fill(buffer, np.random.default_rng(21), segments=30)
    counts = _onsets_by_hand(truth)  # every transition ever added, overwritten ones too
    expected = np.array([[(1 + counts[(p, True)]) ** -0.5, (1 + counts[(p, False)]) ** -0.5] for p in PROPS])
    np.testing.assert_allclose(buffer.literal_weights(), expected)
    copy = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=60, changed=True, rarity=0.5)
    copy.load_state_dict(buffer.state_dict())
    np.testing.assert_array_equal(copy.literal_weights(), buffer.literal_weights())
    a, b = buffer.sample(100, np.random.default_rng(9)), copy.sample(100, np.random.default_rng(9))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_a_checkpoint_without_onset_counts_counts_the_transitions_it_stores() -> None:
    buffer = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=10_000, rarity=1.0)
    truth = _fill(buffer, np.random.default_rng(22), segments=20)
    state = buffer.state_dict()
    del state["onset_total"]
    copy = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=10_000, rarity=1.0)
    copy.load_state_dict(state)
    counts = _onsets_by_hand(truth)  # nothing was overwritten: the stored transitions are all of them
    expected = np.array([[1 / (1 + counts[(p, True)]), 1 / (1 + counts[(p, False)])] for p in PROPS])
    np.testing.assert_allclose(copy.literal_weights(), expected)


def test_rarity_draws_rare_literals_in_proportion_to_their_weights() -> None:
    """Two candidates, a brought about 99 times as often as b: with β = 1 the draw follows the
    weights 1/(1 + n), so b, a uniform draw's half, now takes its rarity's share."""
    rng = np.random.default_rng(4)
    layout = GoalLayout(PROPS, GoalSpace.REACH)
    reach = np.zeros((20_000, len(PROPS)), dtype=bool)
    reach[:, :2] = True  # a and b both hold at the achieved step
    start = np.zeros_like(reach)
    weights = np.ones((len(PROPS), 2))
    weights[0, 0], weights[1, 0] = 1 / 100, 1 / 1  # a: 99 onsets, b: none
    goals, ok = hindsight_goals(
        reach, np.zeros_like(reach, dtype=np.int64), np.zeros(len(reach), dtype=np.int64), layout, 0.5, rng,
        start_labels=start, literal_weights=weights,
    )
    assert ok.all()
    share_b = np.mean([layout.decode(g).reach == (("b", True),) for g in goals[:4000]])
    assert share_b == pytest.approx(100 / 101, abs=0.01)
    uniform, _ = hindsight_goals(
        reach, np.zeros_like(reach, dtype=np.int64), np.zeros(len(reach), dtype=np.int64), layout, 0.5,
        np.random.default_rng(4), start_labels=start,
    )
    assert np.mean([layout.decode(g).reach == (("b", True),) for g in uniform[:4000]]) == pytest.approx(0.5, abs=0.03)


@pytest.mark.parametrize("reach_literals", [1, 3])
def test_equal_literal_weights_draw_exactly_the_uniform_goals(reach_literals: int) -> None:
    rng = np.random.default_rng(8)
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    reach = rng.random((500, len(PROPS))) < 0.5
    start = rng.random((500, len(PROPS))) < 0.5
    counts = rng.integers(0, 2, (500, len(PROPS)))
    window = np.ones(500, dtype=np.int64)
    args = (reach, counts, window, layout, 0.5)
    plain = hindsight_goals(*args, np.random.default_rng(1), start_labels=start, reach_literals=reach_literals)
    weighted = hindsight_goals(
        *args, np.random.default_rng(1), start_labels=start, reach_literals=reach_literals,
        literal_weights=np.full((len(PROPS), 2), 0.25),
    )
    for x, y in zip(plain, weighted, strict=True):
        np.testing.assert_array_equal(x, y)


def test_rarity_relabelling_keeps_goals_achieved_and_favours_rare_literals() -> None:
    """In the buffer: with β = 1 every hindsight goal still held at an achieved step, and the
    literals brought about least often are drawn more often than uniformly."""
    rng = np.random.default_rng(5)
    rare = _buffer(GoalSpace.REACH, RelabelStrategy.FUTURE, ratio=1.0, changed=True, rarity=1.0)
    truth = _fill(rare, rng, segments=300)
    onsets = _onsets_by_hand(truth)
    rarest = min(PROPS, key=lambda p: onsets[(p, True)])
    commonest = max(PROPS, key=lambda p: onsets[(p, True)])
    assert onsets[(rarest, True)] < onsets[(commonest, True)]
    uniform = _buffer(GoalSpace.REACH, RelabelStrategy.FUTURE, ratio=1.0, changed=True)
    _fill(uniform, np.random.default_rng(5), segments=300)

    def share(buffer: SegmentReplayBuffer, prop: str) -> float:
        batch = buffer.sample(4000, np.random.default_rng(6))
        rows = np.flatnonzero(batch.relabelled)
        for b in rows:
            goal = buffer.layout.decode(batch.goal[b])
            assert _consistent_steps(goal, int(batch.index[b]), truth, backwards=False, violations=True)
        return np.mean([buffer.layout.decode(batch.goal[b]).reach[0][0] == prop for b in rows])

    assert share(rare, rarest) > share(uniform, rarest)
    assert share(rare, commonest) < share(uniform, commonest)


def test_literal_weights_of_the_wrong_shape_or_sign_and_negative_rarity_are_refused() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH)
    labels = np.ones((3, len(PROPS)), dtype=bool)
    zeros = np.zeros((3, len(PROPS)), dtype=np.int64)
    for weights in (np.ones((2, 2)), np.zeros((len(PROPS), 2))):
        with pytest.raises(ValueError, match="literal_weights"):
            hindsight_goals(labels, zeros, np.zeros(3, np.int64), layout, 0.5, np.random.default_rng(0), literal_weights=weights)
    with pytest.raises(ValueError, match="relabel_rarity"):
        ReplayConfig(relabel_rarity=-0.5)


def test_reach_literals_below_one_is_refused() -> None:
    with pytest.raises(ValueError, match="reach_literals"):
        ReplayConfig(reach_literals=0)


def test_hindsight_violations_produce_negative_rewards() -> None:
    rng = np.random.default_rng(7)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, RelabelStrategy.FUTURE, ratio=1.0)
    _fill(buffer, rng, segments=200)
    batch = buffer.sample(2000, rng)
    assert (batch.reward[batch.relabelled] < 0).sum() > 20


def test_final_strategy_uses_last_achieved_step_of_segment() -> None:
    rng = np.random.default_rng(1)
    buffer = _buffer(GoalSpace.REACH, RelabelStrategy.FINAL, ratio=1.0)
    truth = _fill(buffer, rng, segments=100)
    batch = buffer.sample(500, rng)
    for b in np.flatnonzero(batch.relabelled):
        i = int(batch.index[b])
        start, end = truth.seg_of[i]
        last = max(j for j in range(start, end) if truth.labels[j])
        (prop, _), = buffer.layout.decode(batch.goal[b]).reach
        assert prop in truth.labels[last] and last >= i


def test_future_relabels_every_offered_transition_that_has_an_achieved_future() -> None:
    rng = np.random.default_rng(2)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, RelabelStrategy.FUTURE, ratio=1.0)
    truth = _fill(buffer, rng, segments=100)
    batch = buffer.sample(1000, rng)
    for b in range(1000):
        i = int(batch.index[b])
        has_future = any(truth.labels[j] for j in range(i, truth.seg_of[i][1]))
        assert bool(batch.relabelled[b]) == has_future


def test_sampling_never_mutates_stored_data() -> None:
    rng = np.random.default_rng(3)
    buffer = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE)
    _fill(buffer, rng, segments=50)
    before = {k: v.copy() for k, v in buffer._data.items()}
    for _ in range(10):
        batch = buffer.sample(128, rng)
        batch.goal[:] = 7.0  # writing to a batch must not reach the store either
        batch.obs[:] = -1.0
    for k, v in buffer._data.items():
        np.testing.assert_array_equal(v, before[k], err_msg=k)


def test_none_strategy_keeps_collected_goals() -> None:
    rng = np.random.default_rng(4)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, RelabelStrategy.NONE)
    _fill(buffer, rng, segments=30)
    batch = buffer.sample(256, rng)
    assert not batch.relabelled.any()
    expected = buffer.layout.encode(Goal.of(reach={"a": True}, maintain={"b": False}))
    np.testing.assert_array_equal(batch.goal, np.broadcast_to(expected, batch.goal.shape))


@pytest.mark.parametrize("strategy", [RelabelStrategy.FUTURE, RelabelStrategy.FINAL, RelabelStrategy.EPISODE])
def test_ratio_zero_offers_no_row_and_keeps_collected_goals(strategy: RelabelStrategy) -> None:
    rng = np.random.default_rng(5)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, strategy, ratio=0.0)
    _fill(buffer, rng, segments=10)
    batch = buffer.sample(64, rng)
    assert not batch.relabelled.any()
    expected = buffer.layout.encode(Goal.of(reach={"a": True}, maintain={"b": False}))
    np.testing.assert_array_equal(batch.goal, np.broadcast_to(expected, batch.goal.shape))


@pytest.mark.parametrize("termination_reward", [0.0, -1.0])
def test_truncation_keeps_bootstrapping_and_termination_stops_it(termination_reward: float) -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, RelabelStrategy.NONE, termination_reward=termination_reward)
    goal = layout.encode(Goal.of(reach={"a": True}, maintain={"b": False}))
    nothing, reached, violated = (
        layout.encode_label(()),
        layout.encode_label(("a",)),
        layout.encode_label(("b",)),
    )
    one = np.zeros((1, 1), np.float32)
    # A segment cut by the time limit, one ended by R = 1, one by R = -1, one by the env terminating
    # on an open goal (R = termination_reward), one by the env terminating as the goal was reached.
    cases = (([nothing], False), ([reached], False), ([violated], False), ([nothing], True), ([reached], True))
    for labels, env_terminated in cases:
        buffer.add_segment(
            obs=one, actions=one, next_obs=one, labels=np.array(labels), start_label=nothing, goal=goal,
            env_terminated=env_terminated,
        )
    batch = buffer.sample(200, np.random.default_rng(0))
    by_index = {int(i): (float(r), bool(t)) for i, r, t in zip(batch.index, batch.reward, batch.terminal, strict=True)}
    assert by_index == {0: (0.0, False), 1: (1.0, True), 2: (-1.0, True), 3: (termination_reward, True), 4: (1.0, True)}


def test_n_step_returns_discount_the_termination_reward_and_stop_there() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG)
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout), gamma=0.5,
        config=ReplayConfig(capacity=100, strategy=RelabelStrategy.NONE, n_step=3, termination_reward=-1.0),
    )
    goal = layout.encode(Goal.of(reach={"a": True}))
    nothing = layout.encode_label(())
    three = np.zeros((3, 1), np.float32)
    buffer.add_segment(obs=three, actions=three, next_obs=three, labels=np.array([nothing] * 3), start_label=nothing,
                       goal=goal, env_terminated=True)  # fmt: skip
    batch = buffer.sample(100, np.random.default_rng(0))
    by_index = {int(i): (float(r), bool(t), int(k)) for i, r, t, k in zip(batch.index, batch.reward, batch.terminal, batch.steps, strict=True)}
    assert by_index == {0: (-0.25, True, 3), 1: (-0.5, True, 2), 2: (-1.0, True, 1)}
    # A goal reached inside the span ends the return there: the later termination does not count.
    buffer.add_segment(obs=three, actions=three, next_obs=three, labels=np.array([nothing, layout.encode_label(("a",)), nothing]),
                       start_label=nothing, goal=goal, env_terminated=True)  # fmt: skip
    batch = buffer.sample(300, np.random.default_rng(1))
    by_index = {int(i): (float(r), bool(t), int(k)) for i, r, t, k in zip(batch.index, batch.reward, batch.terminal, batch.steps, strict=True)}
    assert by_index[3] == (0.5, True, 2) and by_index[4] == (1.0, True, 1) and by_index[5] == (-1.0, True, 1)


def test_termination_reward_outside_minus_one_to_zero_is_refused() -> None:
    with pytest.raises(ValueError, match="termination_reward must be in"):
        ReplayConfig(termination_reward=0.5)


@pytest.mark.parametrize("strategy", [RelabelStrategy.FUTURE, RelabelStrategy.EPISODE])
def test_ring_overwrite_keeps_relabelling_inside_stored_segments(strategy: RelabelStrategy) -> None:
    rng = np.random.default_rng(5)
    buffer = _buffer(GoalSpace.REACH_MAINTAIN_NEG, strategy, capacity=37, violations=False)
    truth = _fill(buffer, rng, segments=80)
    assert len(buffer) == 37 and buffer.total > 37
    for _ in range(20):
        batch = buffer.sample(64, rng)
        assert (batch.index >= buffer.total - 37).all() and (batch.index < buffer.total).all()
        np.testing.assert_array_equal(batch.obs[:, 0], batch.index)
        for b in np.flatnonzero(batch.relabelled):
            i = int(batch.index[b])
            goal = buffer.layout.decode(batch.goal[b])
            steps = _consistent_steps(goal, i, truth, backwards=strategy is RelabelStrategy.EPISODE)
            assert any(j >= buffer.total - 37 for j in steps)


def test_state_dict_round_trip_samples_identically() -> None:
    rng = np.random.default_rng(6)
    buffer = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=50)
    _fill(buffer, rng, segments=20)
    copy = _buffer(GoalSpace.FULL, RelabelStrategy.FUTURE, capacity=50)
    copy.load_state_dict(buffer.state_dict())
    a, b = buffer.sample(100, np.random.default_rng(9)), copy.sample(100, np.random.default_rng(9))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("capacity", [10_000, 150])
def test_n_step_returns_match_a_hand_computed_sum(capacity: int) -> None:
    """reward = Σ_{k<m} γ^k R(g, l[i+k]) with m the first stop (R ≠ 0 or env end) or the segment end;
    next_obs is that of transition i+m-1 and steps = m; terminal iff the sum stopped on a stop."""
    gamma, n = 0.9, 4
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(capacity=capacity, strategy=RelabelStrategy.FUTURE, relabel_ratio=0.5, n_step=n),
        gamma=gamma,
    )  # fmt: skip
    truth = _fill(buffer, np.random.default_rng(7), segments=60)
    batch = buffer.sample(3000, np.random.default_rng(8))
    seen_multi, seen_cut = False, False
    for b in range(len(batch.index)):
        i = int(batch.index[b])
        goal = layout.decode(batch.goal[b])
        _, end = truth.seg_of[i]
        expected, discount, stopped, m = 0.0, 1.0, False, 0
        for k in range(n):
            t = i + k
            if t >= end:
                break
            r, done = goal_reward(np.array([[p in truth.labels[t] for p in PROPS]]), layout.encode_many([goal]), layout)
            expected += discount * float(r[0])
            discount *= gamma
            m = k + 1
            if bool(done[0]) or truth.terminated[t]:
                stopped = True
                break
        assert batch.steps[b] == m
        assert batch.reward[b] == pytest.approx(expected, abs=1e-6)
        assert bool(batch.terminal[b]) == stopped
        assert batch.next_obs[b, 0] == i + m - 1 + 0.5  # the obs column carries the absolute index
        seen_multi |= m > 1
        seen_cut |= m < n and not stopped
    assert seen_multi and seen_cut  # both long sums and sums cut by a segment end were exercised


def test_n_step_needs_the_learners_discount() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH)
    with pytest.raises(ValueError, match="discount"):
        SegmentReplayBuffer(
            obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
            reward_fn=functools.partial(goal_reward, layout=layout), config=ReplayConfig(n_step=3),
        )  # fmt: skip
    with pytest.raises(ValueError):
        ReplayConfig(n_step=0)


def _onset_buffer(share: float, n: int = 4, space: GoalSpace = GoalSpace.FULL) -> tuple[SegmentReplayBuffer, Stored]:
    layout = GoalLayout(PROPS, space)
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(strategy=RelabelStrategy.FUTURE, relabel_ratio=1.0, n_step=n, violation_share=share), gamma=0.9,
    )  # fmt: skip
    return buffer, _fill(buffer, np.random.default_rng(11), segments=80)


def _truth_onset(truth: Stored, i: int, n: int) -> tuple[str | None, int, frozenset[str]]:
    """The proposition false at s_i that turns true first within i..i+n-1 of i's segment (first in
    PROPS on a tie), the step offset k where it does, and the propositions that held up to then."""
    _, end = truth.seg_of[i]
    held = set(truth.start_labels[i])
    for t in range(i, min(i + n, end)):
        held |= truth.labels[t]
        fresh = [p for p in PROPS if p in truth.labels[t] and p not in truth.start_labels[i]]
        if fresh:
            return fresh[0], t - i, frozenset(held)
    return None, -1, frozenset(held)


def test_first_onsets_name_the_proposition_about_to_turn_true() -> None:
    buffer, truth = _onset_buffer(0.0)
    idx = np.arange(buffer.total)
    onsets, held = buffer.first_onsets(idx)
    expected = [_truth_onset(truth, int(i), 4) for i in idx]
    assert [PROPS[k] if k >= 0 else None for k in onsets] == [e[0] for e in expected]
    for row, (onset, _, until) in zip(held, expected, strict=True):
        if onset is not None:
            assert {p for p, h in zip(PROPS, row, strict=True) if h} == until
    assert any(e[0] is None for e in expected) and any(e[0] is not None for e in expected)


def test_violation_share_poses_goals_that_the_next_onset_breaks() -> None:
    n, gamma = 4, 0.9
    buffer, truth = _onset_buffer(1.0, n)
    layout = buffer.layout
    batch = buffer.sample(4000, np.random.default_rng(12))
    posed = 0
    for b in range(len(batch.index)):
        i, goal = int(batch.index[b]), layout.decode(batch.goal[b])
        onset, k, held = _truth_onset(truth, i, n)
        free = [p for p in PROPS if p not in held and p != onset]
        if onset is None or not free:
            continue  # kept its goal
        posed += 1
        (q, q_value), = goal.reach
        assert goal.maintain == ((onset, False),) and q_value and q in free
        # the return is the violation at the onset, discounted: nothing earlier ends the goal
        assert batch.reward[b] == pytest.approx(-(gamma**k), abs=1e-6) and batch.terminal[b] and batch.steps[b] == k + 1
    assert posed > 300


def test_violation_share_outside_zero_to_one_is_refused() -> None:
    with pytest.raises(ValueError, match="violation_share"):
        ReplayConfig(violation_share=1.5)


def _stay_buffer(share: float, n: int = 4, space: GoalSpace = GoalSpace.FULL, maintain_prob: float = 0.5) -> tuple[SegmentReplayBuffer, Stored]:
    layout = GoalLayout(PROPS, space)
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(strategy=RelabelStrategy.FUTURE, relabel_ratio=1.0, n_step=n, stay_share=share, maintain_prob=maintain_prob),
        gamma=0.9,
    )  # fmt: skip
    return buffer, _fill(buffer, np.random.default_rng(21), segments=80, p_true=0.5)


def test_stay_share_poses_safety_goals_that_only_a_break_ends() -> None:
    n, gamma = 4, 0.9
    buffer, truth = _stay_buffer(1.0, n)
    batch = buffer.sample(4000, np.random.default_rng(22))
    posed = broken = kept = 0
    for b in range(len(batch.index)):
        i, goal = int(batch.index[b]), buffer.layout.decode(batch.goal[b])
        start = truth.start_labels[i]
        if not start:
            assert goal.reach  # nothing held at s_i: the row kept a goal with a reach part
            continue
        posed += 1
        assert batch.relabelled[b] and not goal.reach
        stays = [p for p, v in goal.maintain if v]
        avoids = [p for p, v in goal.maintain if not v]
        assert len(stays) == 1 and stays[0] in start and not set(avoids) & start
        # the return: −γ^k at the first step k where a maintained literal breaks, else 0 and bootstrap
        _, end = truth.seg_of[i]
        window = range(i, min(i + n, end))
        k = next((t - i for t in window if goal.reward(truth.labels[t]) < 0), None)
        if k is None:
            kept += 1
            env_end = next((t - i for t in window if truth.terminated[t]), None)
            assert batch.reward[b] == 0.0 and batch.terminal[b] == (env_end is not None)
            assert batch.steps[b] == (len(window) if env_end is None else env_end + 1)
        else:
            broken += 1
            assert batch.reward[b] == pytest.approx(-(gamma**k), abs=1e-6) and batch.terminal[b] and batch.steps[b] == k + 1
    assert posed > 1000 and broken > 100 and kept > 100


def test_stay_share_adds_avoid_literals_by_maintain_prob() -> None:
    buffer, truth = _stay_buffer(1.0, maintain_prob=0.0)
    batch = buffer.sample(2000, np.random.default_rng(23))
    goals = [buffer.layout.decode(g) for g, i in zip(batch.goal, batch.index, strict=True) if truth.start_labels[int(i)]]
    assert goals and all(len(g.maintain) == 1 and g.maintain[0][1] for g in goals)


def test_stay_share_needs_maintain_p_in_the_space_and_a_share_in_zero_to_one() -> None:
    buffer, _ = _stay_buffer(1.0, space=GoalSpace.REACH_MAINTAIN_NEG)
    batch = buffer.sample(500, np.random.default_rng(24))
    assert all(buffer.layout.decode(g).reach for g in batch.goal)  # no stay goal posed
    with pytest.raises(ValueError, match="stay_share"):
        ReplayConfig(stay_share=-0.1)


def _next_goal_buffer(share: float) -> tuple[SegmentReplayBuffer, Stored]:
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    buffer = SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout), config=ReplayConfig(relabel_ratio=0.8, n_step=3, maintain_prob=0.5),
        gamma=0.9, next_goal_share=share,
    )  # fmt: skip
    return buffer, _fill(buffer, np.random.default_rng(31), segments=120, p_true=0.3)


def test_next_goals_are_other_rows_goals_open_where_the_row_s_own_goal_was_achieved() -> None:
    buffer, truth = _next_goal_buffer(1.0)
    batch = buffer.sample(3000, np.random.default_rng(32))
    assert batch.next_goal is not None
    goals = {g.tobytes() for g in batch.goal}
    arrived = 0
    for b in range(len(batch.index)):
        nxt = batch.next_goal[b]
        if not nxt.any():
            continue
        assert nxt.tobytes() in goals  # another row's goal
        if batch.terminal[b] and batch.reward[b] > 0:
            arrived += 1
            reached = truth.labels[int(batch.index[b] + batch.steps[b] - 1)]
            assert buffer.layout.decode(nxt).reward(reached) == 0  # neither achieved nor broken there
    unpaired_arrivals = sum(1 for b in range(len(batch.index)) if batch.terminal[b] and batch.reward[b] > 0 and not batch.next_goal[b].any())
    assert arrived > 200 and unpaired_arrivals < arrived  # most arrivals find one in four draws


def test_a_next_goal_share_pairs_that_share_of_the_rows_and_none_draws_nothing() -> None:
    buffer, _ = _next_goal_buffer(0.5)
    batch = buffer.sample(4000, np.random.default_rng(33))
    ongoing = ~batch.terminal
    assert 0.45 < batch.next_goal[ongoing].any(axis=1).mean() < 0.55
    plain, _ = _next_goal_buffer(0.0)
    unpaired = plain.sample(500, np.random.default_rng(34))
    assert unpaired.next_goal is None and unpaired.to_torch("cpu").next_goal is None
    with pytest.raises(ValueError, match="next_goal_share"):
        SegmentReplayBuffer(obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=plain.layout,
                            reward_fn=plain.reward_fn, config=ReplayConfig(), next_goal_share=1.5)  # fmt: skip
