from __future__ import annotations

import pytest

from ltlx.config.schema import TaskGraphConfig
from ltlx.ltl.templates import PAPER_TEMPLATES, TEMPLATES, template
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal


def test_templates_as_printed_in_the_paper() -> None:
    assert template("sequence-3").fill(["a", "b", "c"]) == "F(a & F(b & F(c)))"
    assert template("strict-sequence-2").fill(["a", "b"]) == "F(a & XF(b))"
    assert template("strict-sequence-3").fill(["a", "b", "c"]) == "F(a & XF(b & F(c)))"
    assert template("chained-until-3").fill(["a", "b", "c"]) == "(!b U a) & (!c U b) & F(c)"
    assert {TEMPLATES[t].family for t in PAPER_TEMPLATES} == {"sequence", "strict-sequence", "chained-until"}
    assert sorted(t.arity for t in TEMPLATES.values() if t.family == "sequence") == [1, 2, 3, 4, 5]


def test_fill_parenthesises_conjunctive_goals() -> None:
    assert template("sequence-2").fill(["a & !b", "c"]) == "F((a & !b) & F(c))"


def test_arity_is_enforced() -> None:
    with pytest.raises(ValueError, match="takes 2"):
        template("sequence-2").fill(["a"])
    with pytest.raises(KeyError):
        template("nope")


@pytest.mark.spot
@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_every_template_compiles_to_a_plannable_task_graph(name: str) -> None:
    t = TEMPLATES[name]
    c = compile_formula(t.fill(["a", "b", "c", "d", "e"][: t.arity]))
    assert c.task_graph.goal_reachable()


def test_hold_templates_are_extra_and_not_the_default() -> None:
    assert template("hold-2").fill(["a", "b"]) == "F(a & (a U b))"
    assert template("hold-3").fill(["a", "b", "c"]) == "F(a & (a U (b & (b U c))))"
    assert [t.arity for t in TEMPLATES.values() if t.family == "hold"] == [2, 3, 4]
    assert not any(TEMPLATES[t].family == "hold" for t in TaskGraphConfig().templates)


@pytest.mark.spot
def test_hold_keeps_each_goal_until_the_next() -> None:
    graph = compile_formula(template("hold-3").fill(["a", "b", "c"])).task_graph
    goals = {g for e in graph.edges for g in e.goals}
    # after a: b is reached while a is kept; after b: c while b is kept
    assert Goal.of(reach={"b": True, "c": False}, maintain={"a": True}) in goals
    assert Goal.of(reach={"c": True}, maintain={"b": True}) in goals
    # a plain sequence has no such constraint
    plain = compile_formula(template("sequence-2").fill(["a", "b"])).task_graph
    assert all(not g.maintain for e in plain.edges for g in e.goals)
