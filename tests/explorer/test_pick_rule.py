"""`pick_rule`: which of the queued hypotheses the explorer pursues from the agent's state."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import Explorer, hypothesis_utility
from ltlx.explorer.hypotheses import Hypothesis, pick_best
from ltlx.taskgraph.goals import Goal
from tests.explorer.toy_explorer import label, toy_explorer

pytestmark = pytest.mark.spot
REACH_A, REACH_B = Goal.of(reach={"a": True}), Goal.of(reach={"b": True})


def _explorer(pick_rule: str) -> tuple[Explorer, tuple[int, ...]]:
    """An explorer that has seen a become true ten times and b once (novel(a) = 0.1, novel(b) = 1)."""
    ex, shape = toy_explorer(ExplorerConfig(pick_rule=pick_rule), np.stack([label(), *[label("a"), label()] * 10, label("b")]))
    ex.refresh(0)
    return ex, shape


def _hypothesis(ex: Explorer, hyp_id: int, formula: str, goals: tuple[Goal, ...]) -> Hypothesis:
    return Hypothesis(id=hyp_id, formula=formula, template="sequence-1", goals=goals, compiled=ex.sampler.compile(formula),
                      step=0, attempts=1, pruned_edges=0)  # fmt: skip


def test_hypothesis_utility_sums_the_desirability_of_its_goals() -> None:
    ex, _ = _explorer("first-edge-utility")
    assert ex.tracker.novelty()[ex.tracker.index(REACH_A)] == pytest.approx(0.1)
    both = _hypothesis(ex, 0, "F(a & F(b))", (REACH_A, REACH_B))
    assert hypothesis_utility(both, ex.tracker) == pytest.approx(1.1)
    assert hypothesis_utility(_hypothesis(ex, 1, "F(a)", (REACH_A,)), ex.tracker) == pytest.approx(0.1)


@pytest.mark.parametrize("rule", ["first-edge", "first-edge-utility"])
def test_the_pick_score_is_the_first_edge_value_times_the_utility_under_its_rule(rule: str) -> None:
    ex, shape = _explorer(rule)
    obs, start = np.zeros(shape, dtype=np.float32), frozenset[str]()
    for h in (_hypothesis(ex, 0, "F(a)", (REACH_A,)), _hypothesis(ex, 1, "F(b)", (REACH_B,))):
        v = ex.first_edge_value(h, obs, start)
        assert v is not None and v > 0
        expected = v if rule == "first-edge" else v * hypothesis_utility(h, ex.tracker)
        assert ex.pick_score(h, obs, start) == pytest.approx(expected)
    done = _hypothesis(ex, 2, "F(a)", (REACH_A,))
    assert ex.pick_score(done, obs, frozenset({"a"})) is None  # satisfied already: nothing to pick


def test_a_likely_first_edge_over_a_stale_goal_loses_to_a_novel_goal_only_under_the_utility_rule() -> None:
    ex, _ = _explorer("first-edge-utility")
    stale, novel = _hypothesis(ex, 0, "F(a)", (REACH_A,)), _hypothesis(ex, 1, "F(b)", (REACH_B,))
    value = {0: 0.9, 1: 0.3}  # a is near certain from here, b is a long shot
    assert pick_best([stale, novel], lambda h: value[h.id]) == 0  # §3.2's rule
    assert pick_best([stale, novel], lambda h: value[h.id] * hypothesis_utility(h, ex.tracker)) == 1  # 0.09 against 0.3


def test_an_unknown_pick_rule_is_refused() -> None:
    with pytest.raises(ValueError, match="pick_rule: expected one of first-edge, first-edge-utility"):
        ExplorerConfig(pick_rule="greedy")
