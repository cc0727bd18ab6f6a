"""The compiled automaton against an independent judge: formula progression (no automaton).

For random co-safe formulas and random finite traces, walking the JSON automaton of `ltlx compile`,
a prefix ends in `accepting` exactly when it is a good prefix, and in `rejecting` exactly when it is
a bad prefix; and exactly one edge matches every letter in every state.
"""

from __future__ import annotations

from itertools import product

import pytest
from hypothesis import given, settings

from ltlx.ltl.formula import Formula, to_spot
from ltlx.ltl.progression import PrefixOracle
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.export import compiled_to_json
from tests.formula_strategies import PROPS, co_safe_formulas, traces

pytestmark = pytest.mark.spot


def _matches(edge: dict, letter: frozenset[str]) -> bool:
    return any(all((p in letter) == v for p, v in cube.items()) for cube in edge["cubes"])


def _step(aut: dict, state: int, letter: frozenset[str]) -> int:
    matching = [e["dst"] for e in aut["edges"] if e["src"] == state and _matches(e, letter)]
    assert len(matching) == 1, f"{len(matching)} edges from {state} match {sorted(letter)}"
    return matching[0]


@settings(max_examples=150, deadline=None)
@given(formula=co_safe_formulas(), trace=traces())
def test_accepting_and_rejecting_are_good_and_bad_prefixes(formula: Formula, trace: list[frozenset[str]]) -> None:
    aut = compiled_to_json(compile_formula(to_spot(formula)))["automaton"]
    oracle = PrefixOracle(formula, alphabet=PROPS)
    state = aut["initial"]
    for i, progressed in enumerate(oracle.run(trace)):
        if i > 0:
            state = _step(aut, state, trace[i - 1])
        assert (state in aut["accepting"]) == oracle.is_good(progressed), (to_spot(formula), trace[:i])
        assert (state in aut["rejecting"]) == oracle.is_bad(progressed), (to_spot(formula), trace[:i])


@settings(max_examples=60, deadline=None)
@given(formula=co_safe_formulas())
def test_exactly_one_edge_matches_every_letter(formula: Formula) -> None:
    aut = compiled_to_json(compile_formula(to_spot(formula)))["automaton"]
    letters = [frozenset(p for p, bit in zip(PROPS, bits, strict=True) if bit) for bits in product((0, 1), repeat=len(PROPS))]
    for state in range(aut["num_states"]):
        for letter in letters:
            _step(aut, state, letter)


def test_oracle_on_the_papers_example() -> None:
    # !y U (w & (!j U r)): visit w avoiding y, then r avoiding j (§4.1).
    from ltlx.ltl.spot_backend import parse_tree

    oracle = PrefixOracle(parse_tree("!y U (w & (!j U r))"))
    verdicts = [(oracle.is_good(s), oracle.is_bad(s)) for s in oracle.run([{"w"}, set(), {"r"}])]
    assert verdicts == [(False, False), (False, False), (False, False), (True, False)]
    assert oracle.is_bad(oracle.run([{"y"}])[-1])
    assert not oracle.is_bad(oracle.run([{"w"}, {"j"}])[-1])  # another w may still come
