"""Plain types shared by every layer (no imports from ltlx)."""

from __future__ import annotations

from typing import NamedTuple

Literal = tuple[str, bool]
"""A proposition and its required truth value: ("y", False) stands for !y."""

Cube = tuple[Literal, ...]
"""A conjunction of literals, sorted by proposition; () is `true`."""

Label = frozenset[str]
"""The set of propositions that hold in one state."""


class Edge(NamedTuple):
    """One automaton transition. A NamedTuple rather than a dataclass: compiling a hypothesis
    creates one per edge, and tuple construction is several times cheaper."""

    src: int
    dst: int
    cubes: tuple[Cube, ...]
    """The label in DNF: the edge is taken when any cube holds."""

    @property
    def guard(self) -> str:
        """The label as text: cubes joined by |, literals sorted by name, e.g. "!j & !r & w & !y"."""
        texts = [" & ".join(p if v else f"!{p}" for p, v in c) or "true" for c in self.cubes]
        if not texts:
            return "false"
        return texts[0] if len(texts) == 1 else " | ".join(f"({t})" if " & " in t else t for t in texts)

    def holds(self, label: frozenset[str]) -> bool:
        return any(all((p in label) == v for p, v in c) for c in self.cubes)
