"""LTL2Action's avoidance-task sampler `Until_<minLev>_<maxLev>_<minConj>_<maxConj>` (spec zoneenv.md §6.1).

Pure and seeded: every draw comes from the caller's `random.Random` (LTL2Action's samplers use
Python's `random`), so `scripts/make_zone_suites.py` and the LTL2Action baseline's training tasks
share one definition. The ZoneEnv distribution `Until_1_2_1_1` is, with probability 1/2 each,
`!a U b` or `!a U (b & (!c U d))` with a, b, c, d distinct.

Order of draws (it fixes the generated suites, so it must not change): the number of conjuncts
(only when min_conj < max_conj), then per conjunct its number of levels (only when
min_levels < max_levels) followed by `rng.sample` of 2·levels propositions from those not used
yet (kept in sorted order). A conjunct's first two propositions form its outermost level.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

from ltlx.ltl.formula import Formula, ap, op


def _uniform_int(rng: random.Random, low: int, high: int) -> int:
    """An integer uniform in [low, high]; draws nothing when low == high."""
    return low if low == high else low + int(rng.random() * (high - low + 1))


def until_chain(props: Sequence[str]) -> Formula:
    """`!p0 U (p1 & (!p2 U (p3 & ...)))`, innermost level `!p_{2k} U p_{2k+1}`."""
    if len(props) < 2 or len(props) % 2:
        raise ValueError(f"an until chain needs an even, positive number of propositions, got {len(props)}")
    inner = op("U", op("Not", ap(props[-2])), ap(props[-1]))
    for k in range(len(props) // 2 - 2, -1, -1):
        inner = op("U", op("Not", ap(props[2 * k])), op("And", ap(props[2 * k + 1]), inner))
    return inner


@dataclass(frozen=True, slots=True)
class UntilSampler:
    """LTL2Action's `Until_a_b_c_d` over `propositions` (all propositions of a task are distinct)."""

    propositions: tuple[str, ...]
    min_levels: int = 1
    max_levels: int = 2
    min_conjuncts: int = 1
    max_conjuncts: int = 1

    def __post_init__(self) -> None:
        if not 1 <= self.min_levels <= self.max_levels or not 1 <= self.min_conjuncts <= self.max_conjuncts:
            raise ValueError("need 1 <= min_levels <= max_levels and 1 <= min_conjuncts <= max_conjuncts")
        if 2 * self.max_levels * self.max_conjuncts > len(self.propositions):
            raise ValueError(
                f"Until_{self.min_levels}_{self.max_levels}_{self.min_conjuncts}_{self.max_conjuncts} needs "
                f"{2 * self.max_levels * self.max_conjuncts} distinct propositions, have {len(self.propositions)}"
            )

    @staticmethod
    def from_name(name: str, propositions: Sequence[str]) -> UntilSampler:
        """Parse LTL2Action's id, e.g. `Until_1_2_1_1`."""
        parts = name.split("_")
        if len(parts) != 5 or parts[0] != "Until" or not all(p.isdigit() for p in parts[1:]):
            raise ValueError(f"expected a sampler id like 'Until_1_2_1_1', got {name!r}")
        a, b, c, d = (int(p) for p in parts[1:])
        return UntilSampler(tuple(sorted(propositions)), a, b, c, d)

    def sample(self, rng: random.Random) -> Formula:
        conjuncts = []
        free = sorted(self.propositions)
        for _ in range(_uniform_int(rng, self.min_conjuncts, self.max_conjuncts)):
            levels = _uniform_int(rng, self.min_levels, self.max_levels)
            chosen = rng.sample(tuple(free), 2 * levels)
            free = [p for p in free if p not in chosen]
            conjuncts.append(until_chain(chosen))
        return conjuncts[0] if len(conjuncts) == 1 else op("And", *conjuncts)
