"""Reachability over an automaton's successor sets (states are 0..n-1)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence


def reachable(succ: Sequence[set[int]] | Mapping[int, set[int]], starts: Iterable[int]) -> set[int]:
    """Every state reachable from `starts` (included) along `succ[q]`, the successors of q."""
    seen = set(starts)
    stack = list(seen)
    while stack:
        for t in succ[stack.pop()]:
            if t not in seen:
                seen.add(t)
                stack.append(t)
    return seen
