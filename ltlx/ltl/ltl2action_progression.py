"""LTL2Action's formula progression (Vaezipoor et al. 2021; spec baselines.md §3.2) on ltlx trees.

LTL2Action conditions its policy on the *progressed formula itself* (a syntax tree), unlike
`ltlx.ltl.progression`, whose DNF-of-obligations form is a decision procedure. Its grammar:
propositions, `!p` (negation on propositions only), And, Or, X, F, G, U, true, false.
`to_ltl2action` rewrites any co-safe ltlx formula into that grammar (M, R, W, ->, <->, xor
and negations over operators are expanded).

One step with the set σ of true propositions (LTL2Action's rules):

- p ↦ true if p ∈ σ else false; !p ↦ its negation;
- And / Or: progress every argument, short-circuit on false / true, merge identical arguments;
- X φ ↦ φ;  F φ ↦ F φ ∨ prog(φ);  G φ ↦ G φ ∧ prog(φ);
- φ U ψ ↦ true if prog(ψ) = true; else with f1 = false if prog(φ) = false, φ U ψ if prog(φ) =
  true, prog(φ) ∧ (φ U ψ) otherwise: f1 if prog(ψ) = false, prog(ψ) ∨ f1 otherwise.

**Simplifier (deviation).** LTL2Action passes every result through Spot's `simplify`. ltlx uses
the pure-Python `simplify` below instead (fast, deterministic, no Spot round trip per step):
constants are folded, nested And/Or are flattened, duplicate arguments dropped, `p & !p` is
false and `p | !p` true, arguments of And/Or are sorted by their Spot text (a canonical order),
and F F φ = F φ, G G φ = G φ, X/F/G of a constant is that constant, true U ψ = F ψ, false U ψ =
ψ, φ U true = true, φ U false = false. Every rule is an equivalence, so a progression reaches
`true` (`false`) exactly when Spot's would have reached an equivalent formula; Spot sometimes
recognises more equivalences, so trees may be larger than LTL2Action's.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable

from ltlx.ltl.formula import FALSE, TRUE, Formula, op, to_spot

GRAMMAR = frozenset({"ap", "tt", "ff", "Not", "And", "Or", "X", "F", "G", "U"})


def to_ltl2action(f: Formula) -> Formula:
    """Rewrite `f` into LTL2Action's grammar (negation on propositions only), then simplify."""
    return simplify(_rewrite(f, negate=False))


def _rewrite(f: Formula, negate: bool) -> Formula:
    k, a = f.kind, f.args
    if k == "ap":
        return op("Not", f) if negate else f
    if k in ("tt", "ff"):
        return (FALSE if k == "tt" else TRUE) if negate else f
    if k == "Not":
        return _rewrite(a[0], not negate)
    if k in ("And", "Or"):
        kind = {"And": "Or", "Or": "And"}[k] if negate else k
        return Formula(kind, tuple(_rewrite(x, negate) for x in a))
    if k == "X":
        return op("X", _rewrite(a[0], negate))
    if k in ("F", "G"):
        kind = {"F": "G", "G": "F"}[k] if negate else k
        return op(kind, _rewrite(a[0], negate))
    if k == "Implies":
        return _rewrite(op("Or", op("Not", a[0]), a[1]), negate)
    if k == "Equiv":
        return _rewrite(op("Or", op("And", a[0], a[1]), op("And", op("Not", a[0]), op("Not", a[1]))), negate)
    if k == "Xor":
        return _rewrite(op("Not", op("Equiv", a[0], a[1])), negate)
    if k == "U":
        if not negate:
            return op("U", _rewrite(a[0], False), _rewrite(a[1], False))
        return _release(_rewrite(a[0], True), _rewrite(a[1], True))  # !(a U b) = !a R !b
    if k == "R":
        if negate:
            return op("U", _rewrite(a[0], True), _rewrite(a[1], True))  # !(a R b) = !a U !b
        return _release(_rewrite(a[0], False), _rewrite(a[1], False))
    if k == "M":  # a M b = b U (a & b); !(a M b) = !a W !b
        if negate:
            return _weak_until(_rewrite(a[0], True), _rewrite(a[1], True))
        x, y = _rewrite(a[0], False), _rewrite(a[1], False)
        return op("U", y, op("And", x, y))
    if k == "W":  # a W b = (a U b) | G a; !(a W b) = !a M !b
        if negate:
            x, y = _rewrite(a[0], True), _rewrite(a[1], True)
            return op("U", y, op("And", x, y))
        return _weak_until(_rewrite(a[0], False), _rewrite(a[1], False))
    raise ValueError(f"unknown formula kind {k!r}")


def _release(x: Formula, y: Formula) -> Formula:
    """x R y = G y | (y U (x & y))."""
    return op("Or", op("G", y), op("U", y, op("And", x, y)))


def _weak_until(x: Formula, y: Formula) -> Formula:
    return op("Or", op("U", x, y), op("G", x))


# ---- simplification --------------------------------------------------------------------------------


@functools.lru_cache(maxsize=65536)
def simplify(f: Formula) -> Formula:
    """Equivalence-preserving clean-up of a formula in LTL2Action's grammar (module docstring)."""
    k = f.kind
    if k in ("ap", "tt", "ff"):
        return f
    if k == "Not":
        inner = f.args[0]
        if inner.kind == "tt":
            return FALSE
        if inner.kind == "ff":
            return TRUE
        if inner.kind != "ap":
            raise ValueError(f"negation on a non-proposition in LTL2Action's grammar: {to_spot(f)}")
        return f
    args = tuple(simplify(a) for a in f.args)
    if k in ("And", "Or"):
        return _nary(k, args)
    if k in ("X", "F", "G"):
        x = args[0]
        if x.kind in ("tt", "ff"):
            return x
        if k in ("F", "G") and x.kind == k:
            return x
        return op(k, x)
    if k == "U":
        lhs, rhs = args
        if rhs.kind in ("tt", "ff"):
            return rhs
        if lhs.kind == "ff":
            return rhs
        if lhs.kind == "tt":
            return simplify(op("F", rhs))
        if lhs == rhs:
            return rhs
        return op("U", lhs, rhs)
    raise ValueError(f"operator {k} is outside LTL2Action's grammar; use to_ltl2action first")


def _nary(kind: str, args: Iterable[Formula]) -> Formula:
    unit, zero = (TRUE, FALSE) if kind == "And" else (FALSE, TRUE)
    flat: dict[Formula, None] = {}
    for a in args:
        for x in a.args if a.kind == kind else (a,):
            if x == zero:
                return zero
            if x != unit:
                flat[x] = None
    literals = {x for x in flat if x.kind == "ap"}
    if any(x.kind == "Not" and x.args[0] in literals for x in flat):
        return zero  # p & !p = false, p | !p = true
    if not flat:
        return unit
    items = sorted(flat, key=to_spot)
    return items[0] if len(items) == 1 else Formula(kind, tuple(items))


# ---- progression -----------------------------------------------------------------------------------


def progress(f: Formula, label: Iterable[str]) -> Formula:
    """One progression step of a formula in LTL2Action's grammar by the set of true propositions."""
    return _progress(f, frozenset(label))


@functools.lru_cache(maxsize=65536)
def _progress(f: Formula, sigma: frozenset[str]) -> Formula:
    return simplify(_step(f, sigma))


def _step(f: Formula, sigma: frozenset[str]) -> Formula:
    k, a = f.kind, f.args
    if k in ("tt", "ff"):
        return f
    if k == "ap":
        return TRUE if f.name in sigma else FALSE
    if k == "Not":
        if a[0].kind != "ap":
            raise ValueError(f"negation on a non-proposition in LTL2Action's grammar: {to_spot(f)}")
        return FALSE if a[0].name in sigma else TRUE
    if k in ("And", "Or"):
        zero = FALSE if k == "And" else TRUE
        out = []
        for x in a:
            px = _step(x, sigma)
            if px == zero:
                return zero  # short-circuit
            out.append(px)
        return _nary(k, out)
    if k == "X":
        return a[0]
    if k == "F":
        return _nary("Or", (f, _step(a[0], sigma)))
    if k == "G":
        return _nary("And", (f, _step(a[0], sigma)))
    if k == "U":
        rhs = _step(a[1], sigma)
        if rhs == TRUE:
            return TRUE
        lhs = _step(a[0], sigma)
        f1 = FALSE if lhs == FALSE else f if lhs == TRUE else _nary("And", (lhs, f))
        return f1 if rhs == FALSE else _nary("Or", (rhs, f1))
    raise ValueError(f"operator {k} is outside LTL2Action's grammar; use to_ltl2action first")
