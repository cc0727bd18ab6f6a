"""Formula progression, and good/bad-prefix verdicts that do not use any automaton.

Progression (Bacchus & Kabanza) rewrites a formula by one letter: prog(f, σ) holds of the rest of a
word exactly when f holds of σ followed by that rest. ltlx represents a progressed formula as a
*monotone DNF over obligations*: a set of clauses, each clause a set of NNF subformulas that must all
hold from the next step on. `true` is {∅} and `false` is ∅. Because obligations are always
subformulas of the original (NNF) formula, the progressions reachable from a formula form a finite
graph, on which two verdicts are decidable by plain graph search:

* a prefix is **good** (every continuation satisfies the formula) iff, from its progression, every
  infinite path of the progression graph reaches `true` — for co-safe formulas in NNF, a word
  satisfies the formula iff its progression reaches `true` after finitely many letters;
* a prefix is **bad** (no continuation satisfies it) iff `true` is unreachable from its progression.

These are the ground truth for the property tests of the compiled automata, and the progression
itself is what LTL2Action conditions on.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from itertools import product

from ltlx.ltl.formula import Formula, nnf, propositions

Clause = frozenset[Formula]
Progressed = frozenset[Clause]
"""A monotone DNF over obligations; frozenset({frozenset()}) is true, frozenset() is false."""

TRUE_STATE: Progressed = frozenset({frozenset()})
FALSE_STATE: Progressed = frozenset()


def _minimise(clauses: Iterable[Clause]) -> Progressed:
    """Drop clauses that contain another clause (absorption: a | (a & b) = a)."""
    unique = sorted(set(clauses), key=len)
    kept: list[Clause] = []
    for c in unique:
        if not any(k <= c for k in kept):
            kept.append(c)
    return frozenset(kept)


def _conj(a: Progressed, b: Progressed) -> Progressed:
    return _minimise(x | y for x in a for y in b)


def _disj(a: Progressed, b: Progressed) -> Progressed:
    return _minimise(a | b)


def _obligation(f: Formula) -> Progressed:
    if f.kind == "tt":
        return TRUE_STATE
    if f.kind == "ff":
        return FALSE_STATE
    return frozenset({frozenset({f})})


def progress_nnf(f: Formula, label: frozenset[str]) -> Progressed:
    """Progress an NNF formula by one letter (the set of true propositions)."""
    k, a = f.kind, f.args
    if k == "tt":
        return TRUE_STATE
    if k == "ff":
        return FALSE_STATE
    if k == "ap":
        return TRUE_STATE if f.name in label else FALSE_STATE
    if k == "Not":  # NNF: only on atomic propositions
        return FALSE_STATE if a[0].name in label else TRUE_STATE
    if k == "And":
        out = TRUE_STATE
        for x in a:
            out = _conj(out, progress_nnf(x, label))
            if not out:
                break
        return out
    if k == "Or":
        out = FALSE_STATE
        for x in a:
            out = _disj(out, progress_nnf(x, label))
        return out
    if k == "X":
        return _obligation(a[0])
    lhs, rhs = progress_nnf(a[0], label), progress_nnf(a[1], label)
    keep = _obligation(f)
    if k == "U":  # a U b = b | (a & X(a U b))
        return _disj(rhs, _conj(lhs, keep))
    if k == "R":  # a R b = b & (a | X(a R b))
        return _conj(rhs, _disj(lhs, keep))
    if k == "W":  # a W b = b | (a & X(a W b))
        return _disj(rhs, _conj(lhs, keep))
    if k == "M":  # a M b = b & (a | X(a M b))
        return _conj(rhs, _disj(lhs, keep))
    raise ValueError(f"not in negation normal form: {k}")


def progress(state: Progressed, label: frozenset[str]) -> Progressed:
    """Progress a DNF of obligations by one letter."""
    out = FALSE_STATE
    for clause in state:
        part = TRUE_STATE
        for obligation in sorted(clause, key=str):
            part = _conj(part, progress_nnf(obligation, label))
            if not part:
                break
        out = _disj(out, part)
    return out


def initial_state(f: Formula) -> Progressed:
    return _obligation(nnf(f))


@dataclass
class PrefixOracle:
    """Decides good/bad prefixes of one co-safe formula by exploring its progression graph.

    Letters range over all subsets of `alphabet` (default: the formula's own propositions;
    letters may contain other propositions too, which the formula ignores).
    """

    formula: Formula
    alphabet: Sequence[str] = ()
    _succ: dict[Progressed, list[Progressed]] = field(default_factory=dict, repr=False)
    _good: dict[Progressed, bool] = field(default_factory=dict, repr=False)
    _satisfiable: dict[Progressed, bool] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        props = tuple(sorted(set(self.alphabet) | set(propositions(self.formula))))
        self._letters = [
            frozenset(p for p, bit in zip(props, bits, strict=True) if bit)
            for bits in product((False, True), repeat=len(props))
        ]
        self.start = initial_state(self.formula)

    def run(self, trace: Iterable[Iterable[str]]) -> list[Progressed]:
        """Progressions after each prefix: [start, after letter 1, after letter 2, ...]."""
        states = [self.start]
        for letter in trace:
            states.append(progress(states[-1], frozenset(letter)))
        return states

    def is_good(self, state: Progressed) -> bool:
        """Every continuation satisfies `state` (it is valid)."""
        self._explore(state)
        return self._good[state]

    def is_bad(self, state: Progressed) -> bool:
        """No continuation satisfies `state` (it is unsatisfiable)."""
        self._explore(state)
        return not self._satisfiable[state]

    def _explore(self, root: Progressed) -> None:
        if root in self._good:
            return
        # Build every progression reachable from root.
        order, stack, seen = [], [root], {root}
        while stack:
            s = stack.pop()
            order.append(s)
            if s not in self._succ:
                self._succ[s] = [progress(s, letter) for letter in self._letters]
            for t in self._succ[s]:
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
        new = [s for s in order if s not in self._good]
        # Good = least fixpoint of "true, or every successor good" (a cycle avoiding true is not good);
        # satisfiable = least fixpoint of "true, or some successor satisfiable" (true is reachable).
        good = _least_fixpoint(new, seen, self._succ, self._good, all)
        sat = _least_fixpoint(new, seen, self._succ, self._satisfiable, any)
        for s in new:
            self._good[s] = good[s]
            self._satisfiable[s] = sat[s]


def _least_fixpoint(
    new: list[Progressed],
    seen: set[Progressed],
    succ: dict[Progressed, list[Progressed]],
    known: dict[Progressed, bool],
    quantifier: Callable[[Iterable[bool]], bool],
) -> dict[Progressed, bool]:
    """Smallest marking with `true` marked where a state is marked once `quantifier` (all / any)
    of its successors are; states decided earlier keep their verdicts."""
    marked = {s: s == TRUE_STATE or known.get(s, False) for s in seen}
    changed = True
    while changed:
        changed = False
        for s in new:
            if not marked[s] and quantifier(marked[t] for t in succ[s]):
                marked[s] = changed = True
    return marked
