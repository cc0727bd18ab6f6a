"""`explorer.novelty: from-state`: novel(g) counted from segments begun where the state's literals held."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import Explorer
from ltlx.explorer.goal_stats import GoalTracker, literal_slots, segment_onsets
from ltlx.taskgraph.goals import Goal
from tests.explorer.toy_explorer import LAYOUT, PROPS, label, labels, toy_explorer

pytestmark = pytest.mark.spot
REACH = {p: Goal.of(reach={p: True}) for p in PROPS}
NOT_A = Goal.of(reach={"a": False})


def test_literal_slots_and_segment_onsets() -> None:
    assert literal_slots(label("b")).tolist() == [0, 3, 4]
    held = np.array([[True, False], [False, False], [True, True], [True, True]])
    assert segment_onsets(held).tolist() == [[False, False], [True, True], [False, False]]


def test_onsets_are_counted_under_every_literal_of_the_segment_start() -> None:
    tr = GoalTracker(LAYOUT, context_counts=True)
    # from {c}: a twice (steps 2 and 4), b once, !a once (step 3), !c once (step 1)
    tr.record_pursuit(REACH["a"], labels((), ("a",), (), ("a", "b")), 0.0, start=label("c"))
    start_slots = [0, 2, 5]  # a false, b false, c true
    for goal, onsets in ((REACH["a"], 2), (REACH["b"], 1), (NOT_A, 1), (Goal.of(reach={"c": False}), 1), (REACH["c"], 0)):
        row = tr.by_start[tr.index(goal)]
        assert row[start_slots].tolist() == [onsets] * 3 and row.sum() == 3 * onsets
    # the start state itself is no onset: c held there and is counted nowhere
    assert tr.by_start[tr.index(REACH["c"])].sum() == 0


def test_novelty_at_takes_the_fewest_onsets_among_the_literals_that_led_to_the_goal() -> None:
    tr = GoalTracker(LAYOUT, context_counts=True)
    for _ in range(4):  # from {} a is brought about four times
        tr.record_pursuit(REACH["a"], labels(("a",)), 0.0, start=label())
    tr.record_pursuit(REACH["a"], labels(("a", "b")), 0.0, start=label("b"))  # from {b} once
    tr.observe(labels(("a",), (), ("a",), ("c",)), labels((), ("a",), (), ()))
    a, c = tr.index(REACH["a"]), tr.index(REACH["c"])
    # from {}: b- reads 4, a- and c- read 5 (the {b} segment began with both false)
    assert tr.novelty_at(label())[a] == pytest.approx(1 / 4)
    # from {b}: b+ has led to a once, fewer than a- (5) and c- (5): the rarest context wins
    assert tr.novelty_at(label("b"))[a] == pytest.approx(1.0)
    # from {c}: c+ never led to a, so it is not counted against it; a- and b- read 5 and 4
    assert tr.novelty_at(label("c"))[a] == pytest.approx(1 / 4)
    # c was never brought about inside a segment: its global novelty 1 / N(c) = 1 / 1
    assert tr.novelty_at(label())[c] == pytest.approx(tr.novelty()[c]) and tr.counts[c] == 1
    assert tr.utility_at(label("b"))[a] == pytest.approx(tr.mean_reward()[a] + 1.0)


def test_the_counts_need_the_option_and_the_startlabel() -> None:
    with pytest.raises(ValueError, match="context_counts=True"):
        GoalTracker(LAYOUT).novelty_at(label())
    with pytest.raises(ValueError, match="pass start="):
        GoalTracker(LAYOUT, context_counts=True).record_pursuit(REACH["a"], labels(("a",)), 0.0)


def test_the_counts_survive_a_checkpoint_and_recombined_goals_get_their_own_row() -> None:
    tr = GoalTracker(LAYOUT, context_counts=True)
    tr.record_pursuit(REACH["a"], labels((), ("a",)), 0.0, start=label("b"))
    both = Goal.of(reach={"a": True, "b": True})
    assert tr.add(both) and tr.by_start.shape == (len(tr), 2 * len(PROPS)) and tr.by_start[tr.index(both)].sum() == 0
    tr.record_pursuit(both, labels(("a", "b")), 0.0, start=label())
    back = GoalTracker(LAYOUT, context_counts=True)
    back.load_state_dict(tr.state_dict())
    assert np.array_equal(back.by_start, tr.by_start) and back.by_start[back.index(both)].sum() == 3
    # a checkpoint written without the counts loads with none
    old = tr.state_dict()
    del old["by_start"]
    fresh = GoalTracker(LAYOUT, context_counts=True)
    fresh.load_state_dict(old)
    assert fresh.by_start.shape == tr.by_start.shape and fresh.by_start.sum() == 0


def _explorer(novelty: str, **config: object) -> tuple[Explorer, tuple[int, ...]]:
    """An explorer that has seen a, b and c; from {a}, b has been brought about 50 times and c once."""
    rows = labels((), ("a",), ("a", "b"), ("a",), ("a", "c"), ("a",), ("b",), (), ("c",), ())
    ex, shape = toy_explorer(ExplorerConfig(novelty=novelty, queue_pick=3, **config), rows)  # type: ignore[arg-type]
    if novelty == "from-state":
        for _ in range(50):
            ex.tracker.record_pursuit(REACH["b"], labels(("a", "b")), 0.0, start=label("a"))
        ex.tracker.record_pursuit(REACH["c"], labels(("a", "c")), 0.0, start=label("a"))
    ex.refresh(0)
    return ex, shape


def test_from_state_draws_skip_goals_that_hold_and_follow_the_novelty_there() -> None:
    ex, _ = _explorer("from-state")
    here = label("a")
    nov = ex.tracker.novelty_at(here)
    assert nov[ex.tracker.index(REACH["c"])] == pytest.approx(1.0) and nov[ex.tracker.index(REACH["b"])] == pytest.approx(1 / 50)
    first_goals = []
    for seed in range(200):
        hyp, _ = ex.sampler.sample(ex.tracker, ex.verdicts, ex.evaluator, np.random.default_rng(seed), step=0, hyp_id=seed, here=here)
        assert hyp is not None
        first_goals.append(hyp.goals[0])
    assert REACH["a"] not in first_goals  # a holds here: F(a) would be done at once
    counts = {g: first_goals.count(g) for g in set(first_goals)}
    assert counts.get(REACH["c"], 0) > 5 * counts.get(REACH["b"], 0)
    # the global novelty (1 / N) sees b and c about as often: N(b) = N(c) = 2
    glob = [ex.sampler.sample(ex.tracker, ex.verdicts, ex.evaluator, np.random.default_rng(s), step=0, hyp_id=s)[0] for s in range(200)]
    assert any(h is not None and h.goals[0] == REACH["a"] for h in glob)


def test_from_state_tasks_are_drawn_for_the_asking_state_and_leave_the_queue_alone() -> None:
    ex, shape = _explorer("from-state", return_unpicked=True)  # the losers were drawn for this state only
    task = ex.start_task(0, np.zeros(shape, dtype=np.float32), label("a"), np.random.default_rng(1), 0)
    assert len(ex.queue) == 0 and ex.sampled == 3
    assert all(g != REACH["a"] for g in task.hypothesis.goals)
    glob, _ = _explorer("global")
    glob.start_task(0, np.zeros(shape, dtype=np.float32), label("a"), np.random.default_rng(1), 0)
    assert glob.sampled == glob.config.queue_refill and len(glob.queue) == glob.config.queue_refill - 3


def test_the_option_is_checked() -> None:
    with pytest.raises(ValueError, match="novelty: expected one of global, from-state"):
        ExplorerConfig(novelty="local")
