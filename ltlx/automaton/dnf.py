"""Small pure operations on DNFs (tuples of cubes), used for node labels l_n(n)."""

from __future__ import annotations

from collections.abc import Iterable

from ltlx.types import Cube


def simplify_dnf(cubes: Iterable[Cube]) -> tuple[Cube, ...]:
    """An equivalent, smaller DNF: drop absorbed cubes and merge pairs that differ in one literal.

    Not guaranteed minimal (that is NP-hard), but exact and deterministic; `true` is ((),).
    """
    current = {frozenset(c) for c in cubes}
    changed = True
    while changed:
        changed = False
        # Absorption: a cube that contains another cube's literals is redundant.
        ordered = sorted(current, key=lambda c: (len(c), sorted(c)))
        kept: list[frozenset[tuple[str, bool]]] = []
        for c in ordered:
            if not any(k <= c for k in kept):
                kept.append(c)
        current = set(kept)
        # Merge (x & p) | (x & !p) into x.
        for a in sorted(current, key=sorted):
            for p, v in sorted(a):
                partner = (a - {(p, v)}) | {(p, not v)}
                if partner in current:
                    current -= {a, partner}
                    current.add(a - {(p, v)})
                    changed = True
                    break
            if changed:
                break
    return tuple(sorted(tuple(sorted(c)) for c in current))
