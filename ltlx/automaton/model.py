"""The automaton ltlx plans on: deterministic, complete, frozen, with no Spot object inside."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from ltlx.types import Cube, Edge

__all__ = ["Automaton", "Edge", "cube_holds", "cube_str", "dnf_str"]


def cube_holds(cube: Cube, label: frozenset[str]) -> bool:
    """A conjunction of literals holds in `label` (the set of true propositions)."""
    return all((p in label) == v for p, v in cube)


def cube_str(cube: Cube) -> str:
    return " & ".join(p if v else f"!{p}" for p, v in cube) if cube else "true"


def dnf_str(cubes: Iterable[Cube]) -> str:
    parts = [cube_str(c) for c in cubes]
    if not parts:
        return "false"
    if len(parts) == 1:
        return parts[0]
    return " | ".join(f"({p})" if " & " in p else p for p in parts)


@dataclass(frozen=True, slots=True)
class Automaton:
    """Deterministic and complete: for every state and letter, exactly one out-edge matches.

    accepting: states from which every continuation satisfies the formula (the task is done).
    rejecting: states from which no accepting state is reachable (the task is violated).
    Both are semantic (see `ltlx.automaton.analysis`); they do not come from acceptance marks.
    """

    propositions: tuple[str, ...]
    num_states: int
    initial: int
    edges: tuple[Edge, ...]
    accepting: frozenset[int]
    rejecting: frozenset[int]
    _out: tuple[tuple[Edge, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        out: list[list[Edge]] = [[] for _ in range(self.num_states)]
        for e in self.edges:
            out[e.src].append(e)
        object.__setattr__(self, "_out", tuple(tuple(es) for es in out))

    def out_edges(self, state: int) -> tuple[Edge, ...]:
        return self._out[state]

    def self_loop(self, state: int) -> Edge | None:
        for e in self._out[state]:
            if e.dst == state:
                return e
        return None

    def step(self, state: int, label: Iterable[str]) -> int:
        """The successor of `state` on the letter whose true propositions are `label`."""
        true = frozenset(label)
        for e in self._out[state]:
            if e.holds(true):
                return e.dst
        raise ValueError(f"no edge from state {state} matches {sorted(true)}: automaton is not complete")

    def run(self, trace: Iterable[Iterable[str]]) -> list[int]:
        """States visited: [initial, after letter 1, ...]."""
        states = [self.initial]
        for label in trace:
            states.append(self.step(states[-1], label))
        return states
