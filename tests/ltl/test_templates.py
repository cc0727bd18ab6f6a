from __future__ import annotations

import pytest

from ltlx.ltl.templates import TEMPLATES, template
from ltlx.taskgraph.compile import compile_formula


def test_templates_as_printed_in_the_paper() -> None:
    assert template("sequence-3").fill(["a", "b", "c"]) == "F(a & F(b & F(c)))"
    assert template("strict-sequence-2").fill(["a", "b"]) == "F(a & XF(b))"
    assert template("strict-sequence-3").fill(["a", "b", "c"]) == "F(a & XF(b & F(c)))"
    assert template("chained-until-3").fill(["a", "b", "c"]) == "(!b U a) & (!c U b) & F(c)"
    assert {t.family for t in TEMPLATES.values()} == {"sequence", "strict-sequence", "chained-until"}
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
