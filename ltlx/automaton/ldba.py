"""A limit-deterministic Büchi automaton with explicit ε-jumps, from a semi-deterministic one (pure).

Spot has no deterministic Büchi automaton for persistence formulas such as `FG a` (none exists),
but its Büchi automaton is *semi-deterministic*: every state reachable from an accepting SCC is
deterministic. Split the states into that deterministic part D (the states reachable from an
accepting state on an accepting cycle) and the rest N. Every accepting run eventually stays in D,
and enters it from N at some step. The ε-LDBA makes the entry an explicit choice:

- **initial part**: macro-states (S_N, S_D), deterministic on letters:
  δ((S_N, S_D), σ) = (δ(S_N, σ) ∩ N, δ(S_N, σ) ∩ D), from ({q0}, ∅). S_D holds the D-states the
  nondeterministic automaton could have entered on the last letter;
- **ε-edges** (S_N, S_D) → d for every d ∈ S_D: "the run entered D at d, now": the jump reads no
  letter, and it is the policy's choice (DeepLTL's ε-actions);
- **accepting part**: D with the original, deterministic edges and acceptance.

A run of the LDBA that jumps at the step where an accepting run of the original automaton enters D
follows that run from then on, so both accept the same words. The macro-state (∅, ∅) is the
rejecting sink of the initial part. Macro-states are sets, so the initial part can be exponential
in |N|; `max_states` bounds it. Letters are enumerated, so `max_propositions` bounds that too.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

from ltlx.automaton.dnf import simplify_dnf
from ltlx.automaton.graph import reachable
from ltlx.types import Cube, Edge

__all__ = ["LimitDeterministic", "LdbaTooLargeError", "limit_deterministic", "minterms_to_dnf"]

MAX_PROPOSITIONS = 10
"""The initial part's edges are computed letter by letter (2^k letters)."""


class LdbaTooLargeError(ValueError):
    """The initial part would exceed the state or proposition bound."""


@dataclass(frozen=True, slots=True)
class LimitDeterministic:
    """The ε-LDBA, with its own state numbers (initial part first, then D, then the sink)."""

    num_states: int
    initial: int
    edges: tuple[Edge, ...]
    epsilon: tuple[tuple[int, int], ...]
    buchi: frozenset[int]
    initial_part: frozenset[int]
    origin: tuple[str, ...]
    """Per state, what it stands for: "{N}|{D}" for a macro-state, "d<q>" for original state q of D."""


def minterms_to_dnf(minterms: Sequence[Cube]) -> tuple[Cube, ...]:
    """An exact DNF of a set of full assignments (cubes over every proposition): all prime
    implicants, found by merging pairs that differ in one literal, round by round."""
    current = {frozenset(c) for c in minterms}
    primes: set[frozenset[tuple[str, bool]]] = set()
    while current:
        merged: set[frozenset[tuple[str, bool]]] = set()
        used: set[frozenset[tuple[str, bool]]] = set()
        for a in current:
            for p, v in a:
                partner = (a - {(p, v)}) | {(p, not v)}
                if partner in current:
                    merged.add(a - {(p, v)})
                    used.update((a, partner))
        primes |= current - used
        current = merged
    return simplify_dnf(tuple(sorted(c)) for c in primes)


def limit_deterministic(
    propositions: Sequence[str],
    num_states: int,
    initial: int,
    edges: Sequence[Edge],
    accepting: Sequence[bool],
    *,
    max_states: int = 5_000,
) -> LimitDeterministic:
    """The ε-LDBA of a complete, semi-deterministic, state-based Büchi automaton (module docstring).

    `accepting[q]`: q is an accepting state on an accepting cycle. Raises ValueError if the part
    reachable from the accepting states is not deterministic, LdbaTooLargeError past the bounds.
    """
    props = tuple(sorted(propositions))
    if len(props) > MAX_PROPOSITIONS:
        raise LdbaTooLargeError(f"{len(props)} propositions; the limit-deterministic construction enumerates letters of at most {MAX_PROPOSITIONS}")
    out: dict[int, list[Edge]] = {q: [] for q in range(num_states)}
    succ: dict[int, set[int]] = {q: set() for q in range(num_states)}
    for e in edges:
        out[e.src].append(e)
        succ[e.src].add(e.dst)
    deterministic = reachable(succ, [q for q in range(num_states) if accepting[q]])
    letters = [frozenset(p for p, on in zip(props, bits, strict=True) if on) for bits in itertools.product((False, True), repeat=len(props))]

    def successors(q: int, letter: frozenset[str]) -> set[int]:
        return {e.dst for e in out[q] if e.holds(letter)}

    for q in sorted(deterministic):
        for letter in letters:
            if len(successors(q, letter)) > 1:
                raise ValueError(f"state {q} is reachable from an accepting state but not deterministic")

    Macro = tuple[frozenset[int], frozenset[int]]
    start: Macro = (frozenset({initial}) - deterministic, frozenset({initial}) & deterministic)
    macros: dict[Macro, int] = {start: 0}
    order: list[Macro] = [start]
    macro_edges: dict[tuple[int, int], list[Cube]] = {}
    for m in order:
        for letter in letters:
            nxt: set[int] = set()
            for q in m[0]:
                nxt |= successors(q, letter)
            target: Macro = (frozenset(nxt - deterministic), frozenset(nxt & deterministic))
            if target not in macros:
                if len(macros) + len(deterministic) >= max_states:
                    raise LdbaTooLargeError(f"the limit-deterministic automaton would exceed {max_states:,} states")
                macros[target] = len(order)
                order.append(target)
            minterm = tuple((p, p in letter) for p in props)
            macro_edges.setdefault((macros[m], macros[target]), []).append(minterm)

    d_ids = {q: len(order) + k for k, q in enumerate(sorted(deterministic))}
    new_edges = [Edge(src, dst, minterms_to_dnf(cubes)) for (src, dst), cubes in macro_edges.items()]
    for q in sorted(deterministic):
        new_edges.extend(Edge(d_ids[q], d_ids[e.dst], e.cubes) for e in out[q])
    epsilon = sorted((macros[m], d_ids[d]) for m in order for d in m[1])
    origin = tuple(
        ["{" + ",".join(map(str, sorted(m[0]))) + "}|{" + ",".join(map(str, sorted(m[1]))) + "}" for m in order]
        + [f"d{q}" for q in sorted(deterministic)]
    )
    return LimitDeterministic(
        num_states=len(order) + len(deterministic),
        initial=0,
        edges=tuple(sorted(new_edges, key=lambda e: (e.src, e.dst))),
        epsilon=tuple(epsilon),
        buchi=frozenset(d_ids[q] for q in deterministic if accepting[q]),
        initial_part=frozenset(range(len(order))),
        origin=origin,
    )
