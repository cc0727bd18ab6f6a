"""Edge values from a hand-made state memory and value function; pruning and weights (Algorithm 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules
from ltlx.explorer.goal_stats import GoalTracker, strengthen
from ltlx.explorer.plausibility import PlausibilityRules, judge
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

pytestmark = pytest.mark.spot
LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
FORMULA = "!c U (a & (!c U b))"  # nodes: 0 initial, 1 rejecting, 2 after a, 3 accepting


def labels(*rows: str) -> np.ndarray:
    return np.array([[p in row for p in "abc"] for row in rows], dtype=bool)


def value_fn(obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """V(s, g) = obs[0] for goals reaching a, obs[1] for goals reaching b, 0.5 otherwise."""
    reach_a = goals[:, LAYOUT.slot("a", next(t for t in LAYOUT.types if t.value == "reach(p)"))] > 0
    reach_b = goals[:, LAYOUT.slot("b", next(t for t in LAYOUT.types if t.value == "reach(p)"))] > 0
    return np.where(reach_a, obs[:, 0], np.where(reach_b, obs[:, 1], 0.5))


def make(rows: list[tuple[str, list[float]]], **rules: object) -> tuple[EdgeEvaluator, GoalTracker]:
    tracker = GoalTracker(LAYOUT)
    memory = StateMemory(LAYOUT.propositions, per_label=8)
    obs = np.array([o for _, o in rows], dtype=np.float32)
    lab = labels(*(r for r, _ in rows))
    tracker.observe(lab, None)
    memory.add(obs, lab, np.random.default_rng(0))
    ev = EdgeEvaluator(layout=LAYOUT, memory=memory, tracker=tracker, values=value_fn, rules=WeightRules(**rules))  # type: ignore[arg-type]
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    return ev, tracker


def test_edge_value_is_the_mean_over_states_satisfying_the_source_label() -> None:
    # The initial node (l_n = true) averages all five states; node 2 (l_n = its entering guards,
    # self-loop included: (a & !b & !c) | (!b & !c)) only the four without b or c.
    rows = [("", [0.2, 0.1]), ("", [0.4, 0.3]), ("a", [0.9, 0.5]), ("a", [0.7, 0.7]), ("b", [0.1, 0.9])]
    ev, _ = make(rows, strengthen_goals=False)
    ann = ev.annotate(compile_formula(FORMULA))
    first = ann.info(0, 2, Goal.of(reach={"a": True, "b": False}, maintain={"c": False}))
    second = ann.info(2, 3, Goal.of(reach={"b": True}, maintain={"c": False}))
    assert first is not None and second is not None
    assert first.states == 5 and first.value == pytest.approx((0.2 + 0.4 + 0.9 + 0.7 + 0.1) / 5)
    assert second.states == 4 and second.value == pytest.approx((0.1 + 0.3 + 0.5 + 0.7) / 4)
    assert second.weight == pytest.approx(-math.log(0.4))
    # a & b never observed together: the direct edge 0 -> 3 is pruned (Figure 2's case), and the plan goes through 2.
    direct = ann.info(0, 3, Goal.of(reach={"a": True, "b": True}, maintain={"c": False}))
    assert direct is not None and math.isinf(direct.weight) and "never observed" in direct.pruned
    assert (0, 3) in ann.pruned_edges()
    assert ann.plan is not None and ann.plan.nodes == (0, 2, 3)


def test_strengthened_goals_are_valued_per_stored_state() -> None:
    rows = [("", [0.2, 0.1]), ("", [0.4, 0.3]), ("a", [0.9, 0.5]), ("a", [0.7, 0.7]), ("b", [0.1, 0.9])]
    ev, _ = make(rows)
    goal = Goal.of(reach={"a": True, "b": False}, maintain={"c": False})
    info = ev.annotate(compile_formula(FORMULA)).info(0, 2, goal)
    # In the a-states both reach literals hold already: the goal is achieved there and stays as it is
    # (valued obs[0]: maintain literals alone would be a safety goal); elsewhere reach(!b) holds or
    # not and reach(a) stays, valued obs[0] too.
    assert info is not None and info.value == pytest.approx((0.2 + 0.4 + 0.9 + 0.7 + 0.1) / 5)
    assert strengthen(goal, {"a"}, GoalSpace.FULL) == goal
    assert strengthen(goal, {"c"}, GoalSpace.FULL) == Goal.of(reach={"a": True}, maintain={"b": False, "c": False})
    assert strengthen(goal, set(), GoalSpace.REACH) == goal  # no maintain slots: unchanged


def test_current_state_values_the_first_edge_and_weights_are_clipped() -> None:
    ev, _ = make([("", [0.5, 0.0]), ("a", [0.9, 0.0]), ("b", [0.5, 0.5])], value_floor=0.01)
    c = compile_formula(FORMULA)
    ann = ev.annotate(c, current=(0, np.array([0.0, 0.0], dtype=np.float32)))
    first = ann.info(0, 2, Goal.of(reach={"a": True, "b": False}, maintain={"c": False}))
    assert first is not None and first.value == 0.0 and first.weight == pytest.approx(-math.log(0.01))
    second = ann.info(2, 3, Goal.of(reach={"b": True}, maintain={"c": False}))
    assert second is not None and second.weight == pytest.approx(-math.log(0.01))  # v = 0 clipped to the floor


def test_utility_variant_adds_novelty_and_reward() -> None:
    ev, tracker = make([("", [0.2, 0.2]), ("a", [0.2, 0.2]), ("b", [0.2, 0.2])], weight_rule="value+utility")
    ann = ev.annotate(compile_formula(FORMULA))
    second = ann.info(2, 3, Goal.of(reach={"b": True}, maintain={"c": False}))
    u = ev.utility(Goal.of(reach={"b": True}, maintain={"c": False}))
    assert u == pytest.approx(1.0)  # untracked conjunction: its most useful tracked part, reach(b) with N = 0
    assert second is not None and second.weight == 0.0  # −log(min(0.2 + 1.0, 1))


def test_unobserved_goals_prune_edges_and_unreachable_nodes() -> None:
    ev, _ = make([("", [0.5, 0.5]), ("b", [0.5, 0.5])])  # a never observed
    ann = ev.annotate(compile_formula(FORMULA))
    assert ann.plan is None and ann.reachable_nodes == frozenset({0})
    assert set(ann.pruned_edges()) == {(0, 2), (0, 3)}


def test_state_memory_is_a_bounded_reservoir_per_label() -> None:
    mem = StateMemory(("a", "b", "c"), per_label=3)
    rng = np.random.default_rng(1)
    for k in range(50):
        mem.add(np.array([[k]]), labels("a"), rng)
    mem.add(np.array([[99]]), labels(""), rng)
    assert len(mem.states[1]) == 3 and mem.seen[1] == 50
    got = mem.states_for(((("a", True),),), limit=10)
    assert got is not None and len(got) == 3 and 99 not in got
    assert mem.states_for(((("c", True),),), limit=10) is None
    restored = StateMemory(("a", "b", "c"), per_label=3)
    restored.load_state_dict(mem.state_dict())
    np.testing.assert_array_equal(restored.states_for(((),), limit=10), mem.states_for(((),), limit=10))
