"""`explorer.eval_last_resort`: where pruning leaves no plan, goals pruned on no positive evidence are kept."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.plausibility import GvfSummary, PlausibilityRules, edge_goal_failure, judge
from ltlx.explorer.policy import apply_evaluation_rules
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalSpace
from tests.explorer.toy_explorer import PROPS, label, toy_explorer

pytestmark = pytest.mark.spot
A, B, C = (Goal.of(reach={p: True}) for p in PROPS)
RULES = PlausibilityRules(tau_reachable=0.2, tau_controllable=0.1)


def _fitted(tracker_seen: np.ndarray, positives: dict[Goal, int]):  # type: ignore[no-untyped-def]
    """The toy explorer's tracker judged by a fit that reads V_seek 0 for b and c (as a GVF with no example of them does)."""
    ex, _ = toy_explorer(ExplorerConfig(), tracker_seen)
    goals = [A, B, C]
    summary = GvfSummary.from_values(1, goals, np.array([[0.9, 0.0, 0.0], [0.5, 0.0, 0.0]]), np.zeros((2, 3)),
                                     positives=[positives.get(g, 0) for g in goals])  # fmt: skip
    return ex.tracker, judge(ex.tracker, summary, RULES)


def test_only_goals_without_positive_evidence_are_let_through() -> None:
    # a seen often; b seen (twice) but the fit held none of it; c never seen
    tracker, verdicts = _fitted(np.stack([label(), label("a"), label(), label("b"), label(), label("a"), label("b")]), {A: 30})
    assert verdicts[B].observed and verdicts[B].reachable is False and verdicts[B].unevidenced
    assert not verdicts[C].observed and verdicts[C].unevidenced and not verdicts[A].unevidenced
    for goal in (B, C, Goal.of(reach={"c": True}, maintain={"a": True})):
        assert edge_goal_failure(goal, tracker, verdicts)  # pruned by default
        assert edge_goal_failure(goal, tracker, verdicts, unevidenced_allowed=True) == ""
    # a stay goal on a condition never seen has no reach literal without evidence: it stays pruned
    never_seen_stay = Goal.of(maintain={"c": True})
    assert edge_goal_failure(never_seen_stay, tracker, verdicts, unevidenced_allowed=True) == "condition c never observed"
    # asking for an achieved literal at once with the unevidenced one is not let through
    assert edge_goal_failure(Goal.of(reach={"a": True, "c": True}), tracker, verdicts, unevidenced_allowed=True)
    # a fit that held examples of b and still read it unreachable is evidence: b stays pruned
    tracker, judged = _fitted(np.stack([label(), label("a"), label(), label("b")]), {A: 30, B: 12})
    assert not judged[B].unevidenced
    assert "unreachable" in edge_goal_failure(B, tracker, judged, unevidenced_allowed=True)


def _explorer(last_resort: bool):  # type: ignore[no-untyped-def]
    """An explorer that has seen a and b, never c (its episode's first state counted, so !c has been seen)."""
    rows = np.stack([label(), label("a"), label(), label("b"), label()])
    ex, shape = toy_explorer(ExplorerConfig(eval_last_resort=last_resort), rows)
    ex.observe(np.zeros((1, *shape), dtype=np.float32), rows[:1], None, np.random.default_rng(0))
    ex.refresh(0)
    return ex, shape


def test_the_task_policy_plans_over_the_unseen_goal_only_when_nothing_else_reaches_acceptance() -> None:
    needs_c = compile_formula("F(a & F c)", GoalSpace.FULL, propositions=PROPS)
    plain, _ = _explorer(False)
    assert plain.planning_evaluator().annotate(needs_c).plan is None  # §3.2: c was never observed
    ex, _ = _explorer(True)
    annotation = ex.planning_evaluator().annotate(needs_c)
    assert annotation.plan is not None
    reached = [step.goal for step in annotation.plan.steps]
    assert ("a", True) in reached[0].reach and reached[-1].reach == (("c", True),)
    # the edge that asks for a and c at once stays pruned: a is evidenced, their union is not
    both = [i for i in annotation.goals if dict(i.goal.reach) == {"a": True, "c": True}]
    assert both and all(math.isinf(i.weight) for i in both)
    # training's own evaluator keeps every criterion
    assert ex.evaluator.annotate(needs_c).plan is None and ex.planning_evaluator() is not ex.evaluator
    # where a plan exists without them, unevidenced goals stay out of it
    either = compile_formula("F a | F c", GoalSpace.FULL, propositions=PROPS)
    kept = ex.planning_evaluator().annotate(either)
    assert kept.plan is not None and len(kept.plan.steps) == 1 and ("a", True) in kept.plan.steps[0].goal.reach
    assert all(math.isinf(i.weight) for i in kept.goals if ("c", True) in i.goal.reach)


def test_the_rule_is_an_evaluation_rule() -> None:
    ex, _ = _explorer(False)
    needs_c = compile_formula("F(a & F c)", GoalSpace.FULL, propositions=PROPS)
    apply_evaluation_rules(ex, {"explorer.eval_last_resort": True})
    assert ex.config.eval_last_resort and ex.planning_evaluator().annotate(needs_c).plan is not None
    with pytest.raises(ValueError, match="explorer.eval_last_resort: expected bool"):
        apply_evaluation_rules(ex, {"explorer.eval_last_resort": "yes"})
