from __future__ import annotations

import pytest

from ltlx.ltl.formula import ap, op
from ltlx.ltl.spot_backend import FormulaSyntaxError, UnsupportedFormulaError, manna_pnueli_class, parse, translate

pytestmark = pytest.mark.spot


@pytest.mark.parametrize(
    ("text", "column"),
    [("a U (b & ", 9), ("a &&& b", 4), (")", 0), ("a b", 2)],
)
def test_syntax_errors_point_at_the_offending_column(text: str, column: int) -> None:
    with pytest.raises(FormulaSyntaxError) as info:
        parse(text)
    assert info.value.column == column
    assert info.value.reason


def test_empty_formula_is_a_syntax_error() -> None:
    with pytest.raises(FormulaSyntaxError):
        parse("   ")


def test_psl_is_rejected() -> None:
    with pytest.raises(UnsupportedFormulaError):
        parse("{a;b}[]-> c")


def test_parse_returns_a_plain_tree_and_classes() -> None:
    p = parse("!y U (w & (!j U r))")
    assert p.tree == op("U", op("Not", ap("y")), op("And", ap("w"), op("U", op("Not", ap("j")), ap("r"))))
    assert p.propositions == ("j", "r", "w", "y")
    assert p.syntactic_guarantee
    assert "guarantee" in manna_pnueli_class(p.normalized).split()
    assert not parse("G !y").syntactic_guarantee
    assert manna_pnueli_class("G !y").split()[0] == "safety"
    assert manna_pnueli_class("GF a") == "recurrence"


def test_translation_is_plain_sorted_data() -> None:
    t = translate("!y U (w & (!j U r))")
    assert (t.num_states, t.initial, t.propositions) == (5, 2, ("j", "r", "w", "y"))
    edge = next(e for e in t.edges if (e.src, e.dst) == (2, 3))
    assert edge.guard == "!j & !r & w & !y"
    assert edge.cubes == ((("j", False), ("r", False), ("w", True), ("y", False)),)
    loop = next(e for e in t.edges if (e.src, e.dst) == (2, 2))
    assert loop.cubes == ((("j", True), ("r", False), ("y", False)), (("w", False), ("y", False)))
    assert [(e.src, e.dst) for e in t.edges] == sorted((e.src, e.dst) for e in t.edges)


def test_hoa_reader_equals_the_bdd_walk_on_random_formulas() -> None:
    # The fast route (Spot's HOA text) must give exactly the automaton of the BDD walk.
    import spot

    from ltlx.ltl import spot_backend as sb

    for f in spot.randltl(["a", "b", "W", "c"], 80, seed=3, tree_size=12):
        aut = spot.translate(f, "Buchi", "deterministic", "complete")
        assert sb._from_hoa(aut.to_str("hoa")) == sb._from_bdds(aut), str(f)
