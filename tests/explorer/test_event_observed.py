"""`event_observed`: a reach goal is valued 0 where it asks for an event no transition has shown."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules
from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.plausibility import PlausibilityRules, judge
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
REACH_NOT_A = Goal.of(reach={"a": False})
REACH_B = Goal.of(reach={"b": True})


def _labels(rows: str) -> np.ndarray:
    return np.array([[p in r for p in "abc"] for r in rows.split(",")], dtype=bool)


def _episode(tracker: GoalTracker, rows: str) -> None:
    """One episode's labels, its first state with no past."""
    labels = _labels(rows)
    tracker.observe(labels[:1], None)
    tracker.observe(labels[1:], labels[:-1])


def test_the_tracker_counts_each_literal_s_events_and_not_first_states() -> None:
    tracker = GoalTracker(LAYOUT)
    _episode(tracker, ",a,ab,a")  # a is brought about once; b once, and undone once; c never
    _episode(tracker, "c,ac")  # c holds from the first state: no event of c
    assert tracker.literal_events.tolist() == [[0, 2], [1, 1], [0, 0]]
    assert tracker.event_observed(("a", True)) and not tracker.event_observed(("a", False))
    assert tracker.event_observed(("b", False)) and not tracker.event_observed(("c", True))
    restored = GoalTracker(LAYOUT)
    restored.load_state_dict(tracker.state_dict())
    assert restored.literal_events.tolist() == tracker.literal_events.tolist()
    old = {k: v for k, v in tracker.state_dict().items() if k != "literal_events"}
    legacy = GoalTracker(LAYOUT)
    legacy.load_state_dict(old)  # a checkpoint without the record rules nothing out
    assert legacy.event_observed(("a", False)) and legacy.event_observed(("c", True))


def _evaluator(rule: bool) -> EdgeEvaluator:
    """a, once brought about, never goes false again (a door once unlocked); b comes and goes."""
    tracker = GoalTracker(LAYOUT)
    for _ in range(3):
        _episode(tracker, ",b,,a,ab,a")
    memory = StateMemory(LAYOUT.propositions, 4)
    labels = _labels(",b,a,ab")
    memory.add(np.zeros((len(labels), 1), np.float32), labels, np.random.default_rng(0))
    ev = EdgeEvaluator(layout=LAYOUT, memory=memory, tracker=tracker, values=lambda o, g: np.full(len(o), 0.6),
                       rules=WeightRules(event_observed=rule))  # fmt: skip
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    return ev


def _first_edge(ev: EdgeEvaluator, formula: str, goal: Goal, label: str) -> tuple[float, str]:
    """(value, why pruned) of `goal` on the first edge, valued at a state labelled `label`."""
    compiled = compile_formula(formula, LAYOUT.space, propositions=LAYOUT.propositions)
    ann = ev.annotate(compiled, (compiled.task_graph.initial, np.zeros(1, np.float32)), frozenset(label) - {""})
    info = next(i for i in ann.goals if i.goal == goal and i.src == compiled.task_graph.initial)
    return info.value, info.pruned


NEVER = "asks for an event never observed"


@pytest.mark.spot
def test_a_goal_asking_to_undo_what_was_never_undone_is_pruned_where_it_holds() -> None:
    assert _first_edge(_evaluator(False), "F(!a)", REACH_NOT_A, "a") == (pytest.approx(0.6), "")  # the critic's word
    value, why = _first_edge(_evaluator(True), "F(!a)", REACH_NOT_A, "a")
    assert np.isnan(value) and why == NEVER
    assert _first_edge(_evaluator(True), "F(b)", REACH_B, "a") == (pytest.approx(0.6), "")  # b has been brought about


@pytest.mark.spot
def test_a_literal_that_already_holds_asks_for_no_event() -> None:
    # from a state without a, !a holds: reach(!a & b) is pursued as reach(b) keeping !a
    goal = Goal.of(reach={"a": False, "b": True})
    assert _first_edge(_evaluator(True), "F(!a & b)", goal, "") == (pytest.approx(0.6), "")
    # from a state with a, the same goal needs a locked again
    assert _first_edge(_evaluator(True), "F(!a & b)", goal, "a")[1] == NEVER


@pytest.mark.spot
def test_a_later_edge_is_pruned_when_every_stored_state_of_its_node_needs_the_event() -> None:
    # F(b & F(!a)): b & !a accepts at once, so the middle node is entered with a holding; its
    # stored states ("a", "ab") have a, and !a was never brought about
    compiled = compile_formula("F(b & F(!a))", LAYOUT.space, propositions=LAYOUT.propositions)
    found = {}
    for rule in (False, True):
        ann = _evaluator(rule).annotate(compiled)
        later = [i for i in ann.goals if i.src != compiled.task_graph.initial and i.goal == REACH_NOT_A]
        assert len(later) == 1 and later[0].states == 2
        assert ann.plan is not None
        found[rule] = (later[0].pruned, [step.goal for step in ann.plan.steps])
    # the shortcut reach(b & !a), pursued from a stored state without a, is what remains
    assert found[False][0] == "" and found[True] == (NEVER, [Goal.of(reach={"a": False, "b": True})])
