from __future__ import annotations

import pytest

from ltlx.taskgraph.compile import (
    FormulaSyntaxError,
    NotCoSafeError,
    UnknownPropositionError,
    cache_info,
    clear_cache,
    compile_formula,
)
from ltlx.taskgraph.goals import GoalSpace

pytestmark = pytest.mark.spot


@pytest.mark.parametrize(
    ("text", "cls"),
    [("G !y", "safety"), ("GF a", "recurrence"), ("FG a", "persistence"), ("F a & G b", "obligation")],
)
def test_non_co_safe_formulas_name_their_class(text: str, cls: str) -> None:
    with pytest.raises(NotCoSafeError, match=f"{cls} property, not co-safe"):
        compile_formula(text)


def test_semantically_co_safe_but_not_syntactically() -> None:
    # G(a) | F(b) ... is obligation; but "a U b | G(false)" simplifies to guarantee.
    c = compile_formula("(a U b) | G false")
    assert c.task_graph.goal_reachable()


def test_aliases_and_proposition_check() -> None:
    c = compile_formula("!y U (w & (!j U r))", propositions=("J", "R", "W", "Y"), aliases={"j": "J", "r": "R", "w": "W", "y": "Y"})
    # Spot reads bare W and R as operators, so its printing quotes them.
    assert c.normalized == '!Y U ("W" & (!J U "R"))' and c.propositions == ("J", "R", "W", "Y")
    with pytest.raises(UnknownPropositionError) as info:
        compile_formula("F x & F J", propositions=("J", "R", "W", "Y"))
    assert info.value.unknown == ("x",) and info.value.valid == ("J", "R", "W", "Y")


def test_syntax_error_propagates() -> None:
    with pytest.raises(FormulaSyntaxError):
        compile_formula("F (a")


def test_cache_is_keyed_by_normalised_formula_and_goal_space() -> None:
    clear_cache()
    a = compile_formula("F(a & F b)")
    b = compile_formula("F (a & (F b))")  # same formula, other spelling
    assert cache_info().hits == 1 and a.automaton is b.automaton
    compile_formula("F(a & F b)", GoalSpace.REACH)
    assert cache_info().misses == 2
    uncached = compile_formula("F(a & F b)", use_cache=False)
    assert uncached.automaton == a.automaton and uncached.automaton is not a.automaton
