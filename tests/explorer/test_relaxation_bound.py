"""`relaxation_bound`: an edge goal is valued no higher than each of its reach literals alone."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules
from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.plausibility import PlausibilityRules, judge
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
REACH_B = Goal.of(reach={"b": True})
REACH_AB = Goal.of(reach={"a": True, "b": True})
B_KEEPING_C = Goal.of(reach={"b": True}, maintain={"c": True})


def _labels(rows: str) -> np.ndarray:
    return np.array([[p in r for p in "abc"] for r in rows.split(",")], dtype=bool)


def _critic(obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """A critic optimistic about every goal but b sought alone from a state without a: a state's
    obs is 1 where a holds. b alone is then hard; the conjunction and the constrained variant read
    0.9 anyway, as a critic that never trained on them may."""
    hard = (goals == LAYOUT.encode(REACH_B)).all(axis=1) & (obs[:, 0] < 0.5)
    return np.where(hard, 0.1, np.where((goals == LAYOUT.encode(REACH_B)).all(axis=1), 0.8, 0.9))


def _evaluator(bound: bool, strength: float = 0.0, tracker: GoalTracker | None = None) -> EdgeEvaluator:
    rows = ",a,b,ab,c,ac,bc"
    tracker = tracker or GoalTracker(LAYOUT, evidence_memory=100)
    tracker.observe(_labels(rows), None)
    memory = StateMemory(LAYOUT.propositions, 4)
    labels = _labels(rows)
    memory.add(labels[:, :1].astype(np.float32), labels, np.random.default_rng(0))
    ev = EdgeEvaluator(
        layout=LAYOUT, memory=memory, tracker=tracker, values=_critic,
        rules=WeightRules(evidence_strength=strength, relaxation_bound=bound),
    )  # fmt: skip
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    return ev


def _value(ev: EdgeEvaluator, formula: str, goal: Goal, label: str, a_holds: bool) -> float:
    compiled = compile_formula(formula, LAYOUT.space, propositions=LAYOUT.propositions)
    obs = np.array([1.0 if a_holds else 0.0], dtype=np.float32)
    ann = ev.annotate(compiled, (compiled.task_graph.initial, obs), frozenset(label))
    return next(i.value for i in ann.goals if i.goal == goal and i.src == compiled.task_graph.initial)


@pytest.mark.spot
def test_a_conjunction_is_valued_at_most_as_its_hardest_literal() -> None:
    # F(a & b): the only edge goal is reach(a & b), from a state where neither holds
    assert _value(_evaluator(False), "F(a & b)", REACH_AB, "", a_holds=False) == pytest.approx(0.9)
    assert _value(_evaluator(True), "F(a & b)", REACH_AB, "", a_holds=False) == pytest.approx(0.1)
    # b alone has nothing to drop: its own value either way
    assert _value(_evaluator(True), "F(b)", REACH_B, "", a_holds=False) == pytest.approx(0.1)
    assert _value(_evaluator(True), "F(b)", REACH_B, "a", a_holds=True) == pytest.approx(0.8)


@pytest.mark.spot
def test_a_constrained_variant_is_bounded_by_its_reach_literal_alone() -> None:
    # c U (b & c): the edge goal is reach(b) keeping c
    compiled = compile_formula("c U (b & c)", LAYOUT.space, propositions=LAYOUT.propositions)
    assert B_KEEPING_C in {g for e in compiled.task_graph.edges if not e.violation for g in e.goals}
    free = _value(_evaluator(False), "c U (b & c)", B_KEEPING_C, "ac", a_holds=True)
    bounded = _value(_evaluator(True), "c U (b & c)", B_KEEPING_C, "ac", a_holds=True)
    assert free == pytest.approx(0.9)  # the critic on reach(b) keeping c
    assert bounded == pytest.approx(0.8)  # reach(b) alone from a state with a


@pytest.mark.spot
def test_the_bound_hears_the_parts_pursuit_record() -> None:
    tracker = GoalTracker(LAYOUT, evidence_memory=100)
    ev = _evaluator(True, strength=5.0, tracker=tracker)
    for _ in range(40):  # reach(b) alone keeps failing from the empty pattern
        tracker.record_pursuit(REACH_B, _labels("c,,c"), 0.0, start=_labels("")[0])
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    attempts = tracker.evidence_of(REACH_B, 0)[1]
    expected = 5 * 0.1 / (5 + attempts)  # b's posterior after its failures, not the conjunction's 0.9
    assert _value(ev, "F(a & b)", REACH_AB, "", a_holds=False) == pytest.approx(expected)


@pytest.mark.spot
def test_the_planner_takes_the_two_edge_path_over_the_shortcut() -> None:
    """F(a & F b) offers reach(a & b) beside reach(a & !b) then reach(b); b is hard without a.
    The first edge, pursued as reach(a) keeping !b from a state without b, is bounded by reach(a)
    alone (0.9); the shortcut by reach(b) alone from the current state (0.1)."""
    compiled = compile_formula("F(a & F(b))", LAYOUT.space, propositions=LAYOUT.propositions)
    obs = np.zeros(1, dtype=np.float32)
    plans = {}
    for bound in (False, True):
        ann = _evaluator(bound).annotate(compiled, (compiled.task_graph.initial, obs), frozenset())
        assert ann.plan is not None
        plans[bound] = [step.goal for step in ann.plan.steps]
    assert plans[False] == [REACH_AB]  # one optimistic edge
    assert plans[True] == [Goal.of(reach={"a": True, "b": False}), REACH_B]
