from __future__ import annotations

import pytest

from ltlx.ltl.formula import ap, op
from ltlx.ltl.spot_backend import (
    FormulaSyntaxError,
    UnsupportedFormulaError,
    manna_pnueli_class,
    parse,
    parse_tree,
    translate,
)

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
    assert parse_tree(p.text) == op("U", op("Not", ap("y")), op("And", ap("w"), op("U", op("Not", ap("j")), ap("r"))))
    assert p.propositions == ("j", "r", "w", "y")
    assert p.syntactic_guarantee
    assert "guarantee" in manna_pnueli_class(p.normalized).split()
    assert not parse("G !y").syntactic_guarantee
    assert manna_pnueli_class("G !y").split()[0] == "safety"
    assert manna_pnueli_class("GF a") == "recurrence"


def test_translation_is_plain_sorted_data() -> None:
    # Raw Spot numbering (ltlx.automaton renumbers canonically); check structure, not numbers.
    t = translate("!y U (w & (!j U r))")
    assert (t.num_states, t.propositions) == (5, ("j", "r", "w", "y"))
    assert len(t.buchi) == len(t.edges) and sum(t.buchi) == 1  # the accepting true-loop
    edge = next(e for e in t.edges if e.guard == "!j & !r & w & !y")
    assert edge.cubes == ((("j", False), ("r", False), ("w", True), ("y", False)),)
    loop = next(e for e in t.edges if e.src == e.dst == t.initial)
    assert loop.cubes == ((("j", True), ("r", False), ("y", False)), (("w", False), ("y", False)))
    assert [(e.src, e.dst) for e in t.edges] == sorted((e.src, e.dst) for e in t.edges)


def test_hoa_reader_equals_the_bdd_walk_on_random_formulas() -> None:
    # The fast route (Spot's HOA text) must give exactly the automaton of the BDD walk.
    import spot

    from ltlx.ltl import spot_backend as sb

    for f in spot.randltl(["a", "b", "W", "c"], 80, seed=3, tree_size=12):
        aut = spot.translate(f, "Buchi", "deterministic", "complete")
        assert sb._from_hoa(aut.to_str("hoa")) == sb._from_bdds(aut), str(f)


def test_translation_does_not_depend_on_what_was_translated_before() -> None:
    # Spot's own translate shares one BDD dictionary, so its state numbering drifts with history;
    # ltlx's must not: the same formula gives the same automaton in a fresh process and after others.
    import json
    import subprocess
    import sys

    import spot

    from ltlx.taskgraph.compile import compile_formula

    pool = spot.randltl(["a", "b", "c"], 400, seed=11, tree_size=10)
    formulas = [str(f) for f in pool if f.is_syntactic_guarantee()][:40]
    first = [compile_formula(f, use_cache=False).automaton for f in formulas]
    assert [compile_formula(f, use_cache=False).automaton for f in reversed(formulas)][::-1] == first
    script = (
        "import json, sys; from ltlx.taskgraph.compile import compile_formula; "
        "a = compile_formula(sys.argv[1]).automaton; print(json.dumps([[e.src, e.dst, e.guard] for e in a.edges]))"
    )
    for f, a in list(zip(formulas, first, strict=True))[:8]:
        out = subprocess.run([sys.executable, "-c", script, f], capture_output=True, text=True, check=True).stdout
        assert json.loads(out) == [[e.src, e.dst, e.guard] for e in a.edges], f
