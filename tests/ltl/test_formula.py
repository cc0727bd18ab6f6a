from __future__ import annotations

import pytest
from hypothesis import given, settings

from ltlx.ltl.formula import Formula, ap, nnf, op, propositions, rename, to_spot
from ltlx.ltl.spot_backend import parse, parse_tree
from tests.formula_strategies import co_safe_formulas


@settings(max_examples=100, deadline=None)
@given(co_safe_formulas())
def test_to_spot_round_trips_through_spots_parser(f: Formula) -> None:
    # Spot may simplify, but it must agree on propositions and reprint its own parse identically.
    printed = to_spot(f)
    assert set(parse(printed).propositions) <= set(propositions(f))
    assert parse(parse(printed).normalized).normalized == parse(printed).normalized


def test_rename_and_propositions() -> None:
    f = parse_tree("!y U (w & (!j U r))")
    g = rename(f, {"y": "Y", "w": "W", "j": "J", "r": "R"})
    assert propositions(g) == ("J", "R", "W", "Y")
    assert to_spot(g) == '!"Y" U ("W" & (!"J" U "R"))'
    assert parse(to_spot(g)).propositions == ("J", "R", "W", "Y")


def test_nnf_pushes_negation_to_propositions() -> None:
    f = op("Not", op("U", ap("a"), op("G", ap("b"))))
    assert nnf(f) == op("R", op("Not", ap("a")), op("U", Formula("tt"), op("Not", ap("b"))))


def test_malformed_nodes_are_rejected() -> None:
    with pytest.raises(ValueError):
        Formula("U", (ap("a"),))
    with pytest.raises(ValueError):
        Formula("ap")
