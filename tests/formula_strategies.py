"""Hypothesis strategies for random co-safe formulas, built as ltlx formula trees (no Spot)."""

from __future__ import annotations

from hypothesis import strategies as st

from ltlx.ltl.formula import TRUE, Formula, ap, op

PROPS = ("a", "b", "c", "d")


def literals(props: tuple[str, ...] = PROPS) -> st.SearchStrategy[Formula]:
    names = st.sampled_from(props)
    return st.one_of(names.map(ap), names.map(lambda p: op("Not", ap(p))))


def co_safe_formulas(props: tuple[str, ...] = PROPS, max_leaves: int = 7) -> st.SearchStrategy[Formula]:
    """The paper's co-safe grammar in negation normal form: literals, &, |, X, F, U, M."""
    leaves = st.one_of(literals(props), st.just(TRUE))

    def extend(children: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        return st.one_of(
            st.tuples(children, children).map(lambda t: op("And", *t)),
            st.tuples(children, children).map(lambda t: op("Or", *t)),
            children.map(lambda f: op("X", f)),
            children.map(lambda f: op("F", f)),
            st.tuples(children, children).map(lambda t: op("U", *t)),
            st.tuples(children, children).map(lambda t: op("M", *t)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def traces(props: tuple[str, ...] = PROPS, max_len: int = 8) -> st.SearchStrategy[list[frozenset[str]]]:
    letter = st.frozensets(st.sampled_from(props), max_size=len(props))
    return st.lists(letter, max_size=max_len)
