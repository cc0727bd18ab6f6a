"""Infinite-horizon automata: DBAs and ε-LDBAs from Spot, and accepting-visit scoring of traces."""

from __future__ import annotations

import contextlib
import subprocess
import sys

import pytest

from ltlx.automaton.analysis import from_omega, strongly_connected
from ltlx.automaton.ldba import LdbaTooLargeError, limit_deterministic, minterms_to_dnf
from ltlx.automaton.model import Automaton
from ltlx.automaton.runs import AcceptingRuns
from ltlx.ltl.spot_backend import translate_omega
from ltlx.taskgraph.compile import NotCoSafeError, compile_formula
from ltlx.types import Edge

pytestmark = pytest.mark.spot


def _runs(formula: str, trace: list[set[str]]) -> AcceptingRuns:
    runs = AcceptingRuns(compile_formula(formula, infinite=True).automaton)
    runs.start(trace[0])
    for label in trace[1:]:
        runs.step(label)
    return runs


def test_gf_a_is_a_dba_whose_accepting_state_is_entered_on_a() -> None:
    a = compile_formula("GF a", infinite=True).automaton
    assert a.acceptance == "buchi" and a.infinite and a.epsilon == () and a.accepting == frozenset()
    (q,) = a.buchi
    assert a.step(0, {"a"}) == q and a.step(q, set()) != q and a.rejecting == frozenset()


def test_spot_marks_on_transient_states_do_not_make_buchi_states() -> None:
    # G !c & XX G !b: Spot marks states 1 and 2 although they lie on no cycle (spec §6.1 #4).
    t = translate_omega("G !c & XXG !b")
    assert sum(t.accepting) == 1
    a = from_omega(t)
    assert len(a.buchi) == 1 and all(a.step(q, set()) == q for q in a.buchi)


def test_fg_a_becomes_an_ldba_with_one_jump_into_the_stay() -> None:
    a = compile_formula("FG a", infinite=True).automaton
    assert a.acceptance == "ldba" and len(a.epsilon) == 1
    src, dst = a.epsilon[0]
    assert src in a.initial_part and dst not in a.initial_part and a.buchi == frozenset({dst})
    assert a.step(dst, {"a"}) == dst and a.step(dst, set()) in a.rejecting  # leaving a after the jump kills that run
    assert a.step(0, {"a"}) == src and a.step(src, set()) == 0  # the run that did not jump waits for a again


def test_ldba_construction_on_a_hand_built_semi_deterministic_automaton() -> None:
    # FG a as Spot writes it: 0 -true-> 0, 0 -a-> 1 (accepting), 1 -a-> 1, 1 -!a-> 2 (sink).
    a_true, a_false = (("a", True),), (("a", False),)
    edges = [Edge(0, 0, ((),)), Edge(0, 1, (a_true,)), Edge(1, 1, (a_true,)), Edge(1, 2, (a_false,)), Edge(2, 2, ((),))]
    ldba = limit_deterministic(("a",), 3, 0, edges, (False, True, False))
    assert ldba.origin[: len(ldba.initial_part)] == ("{0}|{}", "{0}|{1}")
    assert ldba.epsilon == ((1, 2),) and ldba.buchi == frozenset({2}) and ldba.initial_part == frozenset({0, 1})
    with pytest.raises(ValueError, match="not deterministic"):
        limit_deterministic(("a",), 3, 0, [*edges, Edge(1, 0, (a_true,))], (False, True, False))
    with pytest.raises(LdbaTooLargeError):
        limit_deterministic(("a",), 3, 0, edges, (False, True, False), max_states=3)


def test_minterms_to_dnf_is_exact() -> None:
    minterms = [(("a", True), ("b", False)), (("a", True), ("b", True)), (("a", False), ("b", True))]
    assert minterms_to_dnf(minterms) == ((("a", True),), (("b", True),))


def test_infinite_automata_do_not_depend_on_what_the_process_compiled_before() -> None:
    # Spot orders conjuncts, and so shapes a degeneralised automaton, by the order in which the
    # process created them; ltlx translates a canonical copy over fresh names, so a process that
    # compiled other formulas first gets the automata a fresh process gets.
    formulas = ["GF a & GF b", "GF a & GF b & G !c", "GF(a & XF b) & G !c", "FG a & F(b & F c)"]
    for other in ("G !y", "GF a", "FG a", "F a & G b", "(a U b) | G false", "F(a & F b)", "GF b & GF a", "FG b & F(c & F a)"):
        with contextlib.suppress(NotCoSafeError):
            compile_formula(other, use_cache=False)
        compile_formula(other, infinite=True, use_cache=False)
    here = [repr(compile_formula(f, infinite=True, use_cache=False).automaton) for f in formulas]
    code = "import sys\nfrom ltlx.taskgraph.compile import compile_formula\nfor f in sys.argv[1:]: print(repr(compile_formula(f, infinite=True).automaton))"
    fresh = subprocess.run([sys.executable, "-c", code, *formulas], capture_output=True, text=True, check=True).stdout.splitlines()
    assert here == fresh


def test_strongly_connected_components() -> None:
    succ = {0: {1}, 1: {0, 2}, 2: {2}, 3: set()}
    assert sorted(map(sorted, strongly_connected([0, 1, 2, 3], succ))) == [[0, 1], [2], [3]]


def test_accepting_visits_count_labels_in_buchi_states() -> None:
    # GF a & GF b: a visit after each a-then-b.
    trace = [set(), {"a"}, {"a"}, set(), {"b"}, {"b"}, set(), {"a"}, {"b"}]
    runs = _runs("GF a & GF b", trace)
    assert runs.visits == 2 and not runs.dead and runs.steps == len(trace)


def test_rejecting_sink_keeps_the_visits_made_before_it() -> None:
    runs = _runs("GF a & G !c", [{"a"}, set(), {"a"}, {"c"}])
    assert runs.visits == 2 and runs.dead
    assert _runs("GF a & G !c", [{"c"}]).dead


def test_ldba_visits_take_the_best_jump_in_hindsight() -> None:
    # FG a: the longest stay in a counts; leaving a kills only the runs that jumped.
    runs = _runs("FG a", [set(), {"a"}, {"a"}, set(), {"a"}, {"a"}, {"a"}, set()])
    assert runs.visits == 3 and not runs.dead
    stay_avoid = _runs("FG a & G !b", [{"a"}, {"a"}, {"b"}])
    assert stay_avoid.visits == 2 and stay_avoid.dead


def test_accepting_runs_refuse_co_safe_automata() -> None:
    with pytest.raises(ValueError, match="infinite-horizon"):
        AcceptingRuns(compile_formula("F a").automaton)


def test_automaton_refuses_unknown_acceptance() -> None:
    with pytest.raises(ValueError, match="acceptance"):
        Automaton(("a",), 1, 0, (Edge(0, 0, ((),)),), frozenset(), frozenset(), acceptance="parity")
