"""Algorithm 1 on the paper's example formula, the goal-space filter, and edge cases."""

from __future__ import annotations

import pytest

from ltlx.automaton.model import Automaton, Edge
from ltlx.taskgraph.build import build_task_graph
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalSpace

pytestmark = pytest.mark.spot
EXAMPLE = "!y U (w & (!j U r))"


def test_paper_example_task_graph() -> None:
    g = compile_formula(EXAMPLE).task_graph
    # Canonical numbering: 0 initial, 1 "saw w, now !j U r", 2 "y after w", 3 rejecting, 4 accepting.
    assert (g.initial, g.goal_nodes, g.rejecting) == (0, frozenset({4}), frozenset({3}))
    assert [(e.src, e.dst, e.violation) for e in g.edges] == [
        (0, 1, False), (0, 2, False), (0, 3, True), (0, 4, False), (1, 0, False), (1, 2, False),
        (1, 3, True), (1, 4, False), (2, 3, True), (2, 4, False),
    ]  # fmt: skip
    # 0 -> 1 ("w happened, now !j U r"): two self-loop cubes × one out cube.
    assert g.edge(0, 1).goals == (
        Goal.of(reach={"j": False, "r": False, "w": True}, maintain={"y": False}),
        Goal.of(reach={"j": False, "w": True}, maintain={"r": False, "y": False}),
    )
    assert g.edge(1, 4).goals == (Goal.of(reach={"r": True}, maintain={"j": False, "y": False}),)
    assert g.node(0).label == "true"  # the initial node
    assert g.node(1).label == "!j & !r & !y"
    assert g.goal_reachable()


def test_goal_space_filter_drops_goals_and_reports_them() -> None:
    reach_only = compile_formula(EXAMPLE, GoalSpace.REACH).task_graph
    assert reach_only.edges == ()  # every edge needs a maintain or a negative reach
    assert not reach_only.goal_reachable()
    assert all("goal space 'reach'" in d.reason for d in reach_only.dropped)

    avoid = compile_formula("!a U b", GoalSpace.REACH_MAINTAIN_NEG).task_graph
    assert [e.goals for e in avoid.edges if not e.violation] == [(Goal.of(reach={"b": True}, maintain={"a": False}),)]
    assert avoid.goal_reachable()
    for space in GoalSpace:
        for e in compile_formula(EXAMPLE, space).task_graph.edges:
            assert all(goal.fits(space) for goal in e.goals)


def test_edges_from_states_without_self_loop_are_skipped() -> None:
    # X a: the initial state moves on every letter, so no RL policy can wait there.
    g = compile_formula("X a").task_graph
    assert all(e.src != g.initial for e in g.edges)
    assert any(d.goal is None and d.src == g.initial for d in g.dropped)


def test_build_on_a_hand_made_automaton() -> None:
    # 0 --!a--> 0, 0 --a--> 1 (accepting, true loop): F a.
    aut = Automaton(
        propositions=("a",),
        num_states=2,
        initial=0,
        edges=(Edge(0, 0, ((("a", False),),)), Edge(0, 1, ((("a", True),),)), Edge(1, 1, ((),))),
        accepting=frozenset({1}),
        rejecting=frozenset(),
    )
    g = build_task_graph(aut)
    assert [(e.src, e.dst, e.goals) for e in g.edges] == [(0, 1, (Goal.of(reach={"a": True}),))]
    assert g.node(1).label == "true"
