"""Task graphs read under exclusive propositions: goals no label satisfies are dropped, implied literals left out."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from ltlx.taskgraph.build import exclusive_goal
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.export import task_graph_to_json
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.plan import lasso_path

pytestmark = pytest.mark.spot

COLOURS = ("blue", "green", "magenta", "yellow")
ZONES = (COLOURS,)
GROUP_OF = dict.fromkeys(COLOURS, 0)


def _possible_labels(props: tuple[str, ...], grouped: tuple[str, ...]) -> list[frozenset[str]]:
    """Every label over `props` with at most one proposition of `grouped` true."""
    labels = []
    for bits in itertools.product([False, True], repeat=len(props)):
        label = frozenset(p for p, b in zip(props, bits, strict=True) if b)
        if len(label & set(grouped)) <= 1:
            labels.append(label)
    return labels


def test_a_reach_literal_implied_by_another_is_left_out() -> None:
    goal = Goal.of(reach={"blue": False, "green": True}, maintain={"magenta": False})
    assert exclusive_goal(goal, GROUP_OF) == Goal.of(reach={"green": True}, maintain={"magenta": False})
    # in a stay's maintain part too; a proposition outside every group is kept
    stay = Goal.of(maintain={"yellow": True, "blue": False, "x": False})
    assert exclusive_goal(stay, GROUP_OF) == Goal.of(maintain={"yellow": True, "x": False})


def test_a_goal_that_needs_two_of_a_group_at_once_is_impossible() -> None:
    assert exclusive_goal(Goal.of(reach={"blue": True, "green": True}), GROUP_OF) is None
    # maintain literals hold at the goal's last step too
    assert exclusive_goal(Goal.of(reach={"blue": True}, maintain={"green": True}), GROUP_OF) is None
    # different groups may hold together
    assert exclusive_goal(Goal.of(reach={"blue": True, "key": True}), GROUP_OF) == Goal.of(reach={"blue": True, "key": True})


def test_a_reach_literal_implied_only_by_a_maintain_literal_stays() -> None:
    """reach(!yellow) ∧ maintain(green) holds at once in green; without its reach part it would be
    a safety goal that never succeeds."""
    goal = Goal.of(reach={"yellow": False}, maintain={"green": True})
    assert exclusive_goal(goal, GROUP_OF) == goal


def test_the_read_goal_scores_every_possible_label_as_the_original_does() -> None:
    rng = np.random.default_rng(0)
    props = ("blue", "green", "magenta", "yellow", "key")
    labels = _possible_labels(props, COLOURS)
    for _ in range(400):
        literals = {p: (bool(rng.integers(2)), bool(rng.integers(2))) for p in props if rng.random() < 0.5}
        reach = {p: v for p, (is_reach, v) in literals.items() if is_reach}
        maintain = {p: v for p, (is_reach, v) in literals.items() if not is_reach}
        goal = Goal.of(reach, maintain)
        read = exclusive_goal(goal, GROUP_OF)
        if read is None:
            assert all(goal.reward(label) < 1 for label in labels)
        else:
            assert [read.reward(label) for label in labels] == [goal.reward(label) for label in labels], goal


def test_the_three_zone_patrol_plans_its_lap_on_one_colour_at_a_time() -> None:
    formula = "GF blue & GF green & GF yellow & G !magenta"
    plain = compile_formula(formula, infinite=True, use_cache=False).task_graph
    graph = compile_formula(formula, infinite=True, use_cache=False, exclusive=ZONES).task_graph
    assert graph.exclusive == (COLOURS,) and plain.exclusive == ()
    assert Goal.of(reach={"blue": False, "green": True}, maintain={"magenta": False}) in plain.goals
    # every goal left names at most one colour to be in, and no colour it implies leaving
    for goal in graph.goals:
        assert sum(v for _, v in goal.reach + goal.maintain) <= 1
        assert not (any(v for _, v in goal.reach) and any(not v for _, v in goal.reach))
    # the accepting node is entered in blue, where its self-loop (all three colours) cannot hold:
    # no stay, and its edges ask for the next label alone
    assert not any(e.stay for e in graph.edges) and any(e.stay for e in plain.edges)
    reasons = [d.reason for d in graph.dropped if d.goal is not None and d.src == d.dst]
    assert reasons == ["needs blue and green and yellow at once, which the env never labels"]
    lasso = lasso_path(graph)
    assert lasso is not None
    lap = [str(step.goal) for step in lasso.steps[lasso.loop :]]
    assert lap == ["reach(yellow)", "reach(green) ∧ maintain(!magenta)", "reach(blue) ∧ maintain(!magenta)"]


def test_a_state_left_at_once_gets_the_edges_of_a_two_zone_patrol() -> None:
    graph = compile_formula("GF blue & GF green", infinite=True, use_cache=False, exclusive=ZONES).task_graph
    lasso = lasso_path(graph)
    assert lasso is not None
    assert sorted(str(s.goal) for s in lasso.steps[lasso.loop :]) == ["reach(blue)", "reach(green)"]
    # the plain graph keeps the edges of its impossible self-loop (reach(!blue) ∧ maintain(green) …)
    plain = compile_formula("GF blue & GF green", infinite=True, use_cache=False).task_graph
    assert Goal.of(reach={"blue": True, "green": False}) in plain.goals
    assert Goal.of(reach={"blue": True, "green": False}) not in graph.goals


def test_without_groups_touching_the_formula_the_graph_is_table_1s() -> None:
    formula = "!y U (w & (!j U r))"
    plain = compile_formula(formula, use_cache=False)
    untouched = compile_formula(formula, use_cache=False, exclusive=(("blue", "green"), ("w",)))
    assert task_graph_to_json(untouched.task_graph) == task_graph_to_json(plain.task_graph)
    assert "exclusive" not in task_graph_to_json(plain.task_graph)
    read = compile_formula(formula, use_cache=False, exclusive=(("j", "r", "w", "y"),)).task_graph
    assert task_graph_to_json(read)["exclusive"] == [["j", "r", "w", "y"]]
    # Table 1's first edge, reach(!j & !r & w) ∧ maintain(!y), asks for w alone
    first = read.edge(0, 1)
    assert first is not None and Goal.of(reach={"w": True}, maintain={"r": False, "y": False}) in first.goals
    assert all(v for g in first.goals for _, v in g.reach)


def test_the_cache_keeps_graphs_of_both_readings_apart() -> None:
    formula = "F(blue & F green)"
    read = compile_formula(formula, exclusive=ZONES)
    plain = compile_formula(formula)
    assert read.task_graph.exclusive and not plain.task_graph.exclusive
    assert compile_formula(formula, exclusive=ZONES).task_graph is read.task_graph
