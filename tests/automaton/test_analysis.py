"""Semantic accepting/rejecting states on crafted automata, independent of Spot's marks."""

from __future__ import annotations

import pytest

from ltlx.automaton.analysis import dead_states, universal_states
from ltlx.automaton.dnf import simplify_dnf
from ltlx.taskgraph.compile import compile_formula


def test_transient_marked_state_is_not_accepting() -> None:
    # 0 -(marked)-> 1, 1 loops unmarked: a mark on a transient edge accepts nothing.
    edges = [(0, 1, True), (1, 1, False)]
    assert universal_states(2, edges) == frozenset()
    assert dead_states(2, edges, frozenset()) == frozenset({0, 1})


def test_universal_needs_every_cycle_accepting() -> None:
    # 0 loops marked; 0 -> 1 unmarked, 1 -> 0 marked: every cycle passes a mark, so both universal.
    assert universal_states(2, [(0, 0, True), (0, 1, False), (1, 0, True)]) == frozenset({0, 1})
    # 1 -> 1 unmarked self-loop breaks it for both.
    assert universal_states(2, [(0, 0, True), (0, 1, False), (1, 1, False), (1, 0, True)]) == frozenset()


@pytest.mark.spot
def test_spot_example_states() -> None:
    a = compile_formula("!y U (w & (!j U r))").automaton
    assert (a.initial, a.accepting, a.rejecting) == (0, frozenset({4}), frozenset({3}))
    assert a.run([{"w"}, set(), {"r"}]) == [0, 1, 1, 4]
    assert a.step(0, {"y"}) == 3


def test_simplify_dnf() -> None:
    a, na, b = ("a", True), ("a", False), ("b", True)
    assert simplify_dnf([(a, b), (na, b)]) == ((b,),)
    assert simplify_dnf([(a,), (a, b)]) == ((a,),)
    assert simplify_dnf([(a,), (na,)]) == ((),)
    assert simplify_dnf([]) == ()
