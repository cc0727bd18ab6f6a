"""LTL2Action's progression (ltlx.ltl.ltl2action_progression) against the independent PrefixOracle."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlx.ltl.formula import FALSE, TRUE, ap, op
from ltlx.ltl.ltl2action_progression import progress, simplify, to_ltl2action
from ltlx.ltl.progression import PrefixOracle
from ltlx.ltl.progression import progress as dnf_progress
from ltlx.ltl.samplers import UntilSampler
from tests.formula_strategies import PROPS, co_safe_formulas, traces


@settings(max_examples=300, deadline=None)
@given(co_safe_formulas(), traces(), traces(max_len=6))
def test_progression_agrees_with_the_prefix_oracle(formula, trace, continuation):
    """After any prefix w, prog(f, w) is true only on good prefixes, false only on bad ones, and it
    has the same good/bad verdicts as the oracle's own progression after every continuation u."""
    oracle = PrefixOracle(formula, PROPS)
    f = to_ltl2action(formula)
    if f == TRUE:
        assert oracle.is_good(oracle.start)
    states = oracle.run(trace)
    for letter, state in zip(trace, states[1:], strict=True):
        f = progress(f, letter)
        if f == TRUE:
            assert oracle.is_good(state)
        if f == FALSE:
            assert oracle.is_bad(state)
    judge = PrefixOracle(f, PROPS)
    mine, theirs = judge.start, states[-1]
    for letter in [frozenset(), *continuation]:
        mine, theirs = _step(mine, letter), _step(theirs, letter)
        assert judge.is_good(mine) == oracle.is_good(theirs)
        assert judge.is_bad(mine) == oracle.is_bad(theirs)


def _step(state, letter):
    return dnf_progress(state, frozenset(letter))


def test_the_rules_on_the_papers_example():
    y, w, j, r = (ap(p) for p in "ywjr")
    f = to_ltl2action(op("U", op("Not", y), op("And", w, op("U", op("Not", j), r))))
    after_w = progress(f, {"w"})
    assert after_w == simplify(op("Or", op("U", op("Not", j), r), f))
    assert progress(after_w, {"j"}) == f  # the inner until failed, the outer one still waits for w
    assert progress(after_w, {"r"}) == TRUE
    assert progress(f, {"y"}) == FALSE
    assert progress(op("F", y), {"y"}) == TRUE and progress(op("F", y), set()) == op("F", y)
    assert progress(op("X", y), set()) == y


def test_rewriting_removes_operators_outside_the_grammar():
    a, b = ap("a"), ap("b")
    assert to_ltl2action(op("M", a, b)) == op("U", b, op("And", a, b))
    assert to_ltl2action(op("Not", op("F", a))) == op("G", op("Not", a))
    assert to_ltl2action(op("Not", op("Or", a, b))) == op("And", op("Not", a), op("Not", b))
    assert to_ltl2action(op("And", a, op("Not", a))) == FALSE
    assert to_ltl2action(op("U", TRUE, a)) == op("F", a)


@given(st.integers(0, 2**32 - 1))
def test_until_sampler_draws_distinct_propositions(seed):
    f = UntilSampler(("J", "R", "W", "Y")).sample(random.Random(seed))
    names = []

    def walk(g):
        if g.kind == "ap":
            names.append(g.name)
        for x in g.args:
            walk(x)

    walk(f)
    assert len(names) in (2, 4) and len(set(names)) == len(names)


def test_until_sampler_levels_are_half_and_half():
    rng = random.Random(0)
    sampler = UntilSampler.from_name("Until_1_2_1_1", ("J", "R", "W", "Y"))
    two_level = sum(sampler.sample(rng).args[1].kind == "And" for _ in range(2000))
    assert 900 <= two_level <= 1100
