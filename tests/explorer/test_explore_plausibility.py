"""Plausibility filters on crafted statistics, and recombination of mastered goals."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.plausibility import GvfSummary, PlausibilityRules, edge_goal_failure, judge
from ltlx.explorer.recombination import conjoin, mastered, recombine
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
A, B, C = (Goal.of(reach={p: True}) for p in "abc")
NOT_A = Goal.of(reach={"a": False})
RULES = PlausibilityRules(tau_reachable=0.2, tau_controllable=0.1)


def labels(*rows: str) -> np.ndarray:
    return np.array([[p in row for p in "abc"] for row in rows], dtype=bool)


def tracker_with(*rows: str) -> GoalTracker:
    t = GoalTracker(LAYOUT)
    seq = labels(*rows)
    t.observe(seq[:1], None)
    t.observe(seq[1:], seq[:-1])
    return t


def summary(values: dict[Goal, tuple[float, float, float]]) -> GvfSummary:
    """goal -> (max V_seek, mean V_seek, mean forced)."""
    return GvfSummary(
        step=1,
        reach_value={g: v[0] for g, v in values.items()},
        seek_mean={g: v[1] for g, v in values.items()},
        forced_mean={g: v[2] for g, v in values.items()},
    )


def test_observed_reachable_controllable() -> None:
    t = tracker_with("", "a", "", "b", "", "", "", "", "", "")
    s = summary({A: (0.9, 0.5, 0.0), B: (0.1, 0.05, 0.0), NOT_A: (1.0, 0.99, 0.98), C: (0.9, 0.5, 0.0)})
    v = judge(t, s, RULES)
    assert v[A].plausible and v[A].reachable and v[A].controllable
    assert v[B].observed and v[B].reachable is False and not v[B].plausible  # seen, but max V_seek 0.1 < τ1
    assert not v[C].observed and not v[C].plausible  # the GVF says reachable, but c was never seen
    assert v[NOT_A].controllable is False and v[NOT_A].passive  # happens whether sought or avoided
    assert not v[NOT_A].plausible and v[NOT_A].edge_ok  # kept out of hypotheses, but prunes no edge
    # Goals without a GVF yet: only "observed" can prune.
    unknown = judge(t, None, RULES)
    assert unknown[A].plausible and unknown[A].reachable is None and not unknown[C].plausible


def test_a_fit_without_enough_positive_examples_of_a_goal_does_not_judge_it() -> None:
    t = tracker_with("", "a", "", "b", "", "", "", "", "", "")
    values = {A: (0.9, 0.5, 0.0), B: (0.0, 0.0, 0.0)}  # b was seen once, but no sampled transition reached it
    goals = list(values)
    fitted = GvfSummary.from_values(
        1, goals, np.array([[values[g][0] for g in goals], [0.1, 0.0]]), np.zeros((2, 2)), positives=[40, 0]
    )
    assert fitted.positives == {A: 40, B: 0}
    paper = judge(t, fitted, RULES)  # min_positives 0: a GVF that never saw b reads 0 and prunes it
    assert paper[B].reachable is False and not paper[B].plausible
    rules = PlausibilityRules(tau_reachable=0.2, tau_controllable=0.1, min_positives=1)
    v = judge(t, fitted, rules)
    assert v[B].reachable is None and v[B].controllable is None and v[B].plausible  # unknown, as before a fit
    assert v[B].reach_value == 0.0  # the fit's reading is still reported
    assert v[A].reachable is True and v[A].controllable is True  # enough examples: judged as always
    enough = judge(t, fitted, PlausibilityRules(tau_reachable=0.2, tau_controllable=0.1, min_positives=41))
    assert enough[A].reachable is None  # 40 < 41
    # A summary without counts (older checkpoints, hand-made summaries) judges every goal.
    legacy = judge(t, summary(values), rules)
    assert legacy[B].reachable is False


def test_as_printed_rule_inverts_the_controllability_test() -> None:
    t = tracker_with("", "a")
    s = summary({A: (0.9, 0.5, 0.0), NOT_A: (1.0, 0.99, 0.98)})
    v = judge(t, s, PlausibilityRules(0.2, 0.1, controllable_rule="as-printed"))
    assert v[A].controllable is False and v[NOT_A].controllable is True


def test_edge_goal_failures_name_the_reason() -> None:
    t = tracker_with("", "a", "", "b", "", "", "", "")
    s = summary({A: (0.9, 0.5, 0.0), B: (0.9, 0.5, 0.0), NOT_A: (1.0, 0.99, 0.98), C: (0.9, 0.5, 0.0)})
    v = judge(t, s, RULES)
    assert edge_goal_failure(Goal.of(reach={"a": True}, maintain={"b": False}), t, v) == ""
    assert "never observed" in edge_goal_failure(Goal.of(reach={"a": True, "b": True}), t, v)  # Figure 2
    assert "unobserved" in edge_goal_failure(Goal.of(reach={"c": True}), t, v) or "never observed" in edge_goal_failure(C, t, v)
    v2 = judge(t, summary({A: (0.05, 0.01, 0.0)}), RULES)
    assert "unreachable" in edge_goal_failure(Goal.of(reach={"a": True}, maintain={"c": False}), t, v2)


def test_reach_rule_judges_maintain_literals_one_by_one() -> None:
    # a and b were each seen, never together: b then a, the way a key is fetched, then a door faced
    t = tracker_with("", "b", "", "a", "", "")
    keep_b_reach_a = Goal.of(reach={"a": True}, maintain={"b": True})
    both = Goal.of(reach={"a": True, "b": True})
    t.add(both)  # a tracked conjunction, never observed
    v = judge(t, summary({A: (0.9, 0.5, 0.0), B: (0.9, 0.5, 0.0)}), RULES)
    assert "never observed" in edge_goal_failure(keep_b_reach_a, t, v)
    assert edge_goal_failure(keep_b_reach_a, t, v, "reach") == ""
    # the reach part must still have been seen at once, and each kept literal on its own
    assert "never observed" in edge_goal_failure(both, t, v, "reach")
    assert "never observed" in edge_goal_failure(Goal.of(reach={"a": True}, maintain={"c": True}), t, v, "reach")
    # a kept literal's own verdict still prunes
    v2 = judge(t, summary({A: (0.9, 0.5, 0.0), B: (0.05, 0.01, 0.0)}), RULES)
    assert "unreachable" in edge_goal_failure(keep_b_reach_a, t, v2, "reach")
    with pytest.raises(ValueError, match="observed"):
        edge_goal_failure(keep_b_reach_a, t, v, "everything")


def test_recombination_conjoins_mastered_goals_only() -> None:
    t = GoalTracker(LAYOUT)
    keep_b = Goal.of(maintain={"b": False})
    for _ in range(6):
        t.record_pursuit(Goal.of(reach={"a": True}, maintain={"b": False}), labels("", "a"), 0.0)
        t.record_pursuit(C, labels("c"), 0.0)
        t.record_pursuit(B, labels(""), 0.0)  # never reached: not mastered
    done = {t.goals[k] for k in mastered(t, tau_mastered=0.7, min_attempts=5)}
    assert done == {A, keep_b, C}
    added = recombine(t, tau_mastered=0.7, min_attempts=5, max_literals=2, max_tracked=64)
    assert set(added) == {Goal.of(reach={"a": True}, maintain={"b": False}), Goal.of(reach={"a": True, "c": True}),
                          Goal.of(reach={"c": True}, maintain={"b": False})}  # fmt: skip
    assert all(t.recombined[t.index(g)] for g in added) and all(t.counts[t.index(g)] == 0 for g in added)
    assert recombine(t, tau_mastered=0.7, min_attempts=5, max_literals=2, max_tracked=64) == []  # nothing new
    assert conjoin(A, NOT_A) is None
    assert conjoin(Goal.of(reach={"a": True}), Goal.of(maintain={"a": True})) == A


def test_recombination_respects_caps_and_plausibility() -> None:
    t = GoalTracker(LAYOUT)
    for _ in range(5):
        t.record_pursuit(A, labels("a"), 0.0)
        t.record_pursuit(C, labels("c"), 0.0)
    assert recombine(t, tau_mastered=0.7, min_attempts=5, max_literals=3, max_tracked=len(t)) == []
    v = judge(t, summary({C: (0.01, 0.0, 0.0)}), RULES)  # c unreachable (and unobserved)
    assert recombine(t, tau_mastered=0.7, min_attempts=5, max_literals=3, max_tracked=64, verdicts=v) == []


def test_a_mastered_condition_is_controllable_whatever_the_gap_with_the_option() -> None:
    keep_a = Goal.of(maintain={"a": True})  # the same condition as reach(a)
    t = tracker_with("", "a", "", "a", "")
    for _ in range(10):  # reach(a) pursued ten times, each time achieved
        t.record_pursuit(A, labels("", "a"), 1.0)
    low_gap = summary({A: (0.9, 0.06, 0.03), keep_a: (0.9, 0.04, 0.03)})  # gaps 0.03 and 0.01 < τ2 0.1
    paper = judge(t, low_gap, RULES)
    assert paper[A].controllable is False and paper[keep_a].controllable is False
    proven = judge(t, low_gap, PlausibilityRules(0.2, 0.1, mastered_controllable=True, tau_proven=0.7, min_attempts=5))
    assert proven[A].controllable and proven[keep_a].controllable  # reach(a) mastered: condition a is proven
    assert edge_goal_failure(Goal.of(reach={"a": True, "b": False}), t, proven) == ""
    few = judge(t, low_gap, PlausibilityRules(0.2, 0.1, mastered_controllable=True, tau_proven=0.7, min_attempts=20))
    assert few[A].controllable is False  # ten pursuits are not enough evidence at min_attempts 20


def test_tau_proven_keeps_a_goal_reached_most_times_controllable_below_tau_mastered() -> None:
    t = tracker_with("", "a", "", "a", "")
    for k in range(10):  # reach(a) pursued ten times, six achieved: 0.6, just under τ3 = 0.7
        t.record_pursuit(A, labels("", "a" if k < 6 else ""), 1.0 if k < 6 else 0.0)
    low_gap = summary({A: (0.9, 0.06, 0.03)})
    at_mastery = judge(t, low_gap, PlausibilityRules(0.2, 0.1, mastered_controllable=True, tau_proven=0.7, min_attempts=5))
    assert at_mastery[A].controllable is False
    at_half = judge(t, low_gap, PlausibilityRules(0.2, 0.1, mastered_controllable=True, tau_proven=0.5, min_attempts=5))
    assert at_half[A].controllable is True


def test_tau_proven_is_a_rate() -> None:
    import pytest

    from ltlx.explorer.config import ExplorerConfig

    with pytest.raises(ValueError, match="tau_proven"):
        ExplorerConfig(tau_proven=1.5)
