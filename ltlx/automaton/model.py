"""The automaton ltlx plans on: deterministic on letters, complete, frozen, with no Spot object inside.

Three kinds (`Automaton.acceptance`):

- ``co-safe``: a deterministic automaton whose `accepting` states end the task (a good prefix was
  read) — every co-safe formula.
- ``buchi``: a deterministic Büchi automaton with state-based acceptance for an infinite-horizon
  formula; nothing ends the task, a run is accepting when it is in a `buchi` state infinitely often.
- ``ldba``: a limit-deterministic Büchi automaton, deterministic on letters everywhere, plus
  ε-edges from its initial part into its accepting part (`epsilon`). An ε-edge reads no letter:
  taking it is a choice the policy makes (the jump "from now on I stay in the accepting part"),
  as in DeepLTL's LDBAs. The run that never jumps stays in `initial_part`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from ltlx.types import Cube, Edge

__all__ = ["ACCEPTANCE_KINDS", "Automaton", "Edge", "cube_holds", "cube_str", "dnf_str"]

ACCEPTANCE_KINDS = ("co-safe", "buchi", "ldba")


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

    accepting: states from which every continuation satisfies the formula (the task is done);
    always empty for infinite-horizon automata, whose task never ends.
    rejecting: states from which no accepting state (co-safe) or no `buchi` state (infinite) is
    reachable (the task is violated: a rejecting sink).
    buchi: infinite-horizon automata only: the states on accepting cycles (state-based Büchi
    acceptance; a Spot mark on a transient state does not count).
    All are semantic (see `ltlx.automaton.analysis`); they do not come from acceptance marks alone.
    """

    propositions: tuple[str, ...]
    num_states: int
    initial: int
    edges: tuple[Edge, ...]
    accepting: frozenset[int]
    rejecting: frozenset[int]
    acceptance: str = "co-safe"
    buchi: frozenset[int] = frozenset()
    epsilon: tuple[tuple[int, int], ...] = ()
    """ldba only: (src, dst) jumps from the initial part into the accepting part, sorted."""
    initial_part: frozenset[int] = frozenset()
    """ldba only: the states of the deterministic initial part (the run that has not jumped)."""
    _out: tuple[tuple[Edge, ...], ...] = field(init=False, repr=False, compare=False)
    _eps: tuple[tuple[int, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.acceptance not in ACCEPTANCE_KINDS:
            raise ValueError(f"acceptance must be one of {ACCEPTANCE_KINDS}, got {self.acceptance!r}")
        out: list[list[Edge]] = [[] for _ in range(self.num_states)]
        for e in self.edges:
            out[e.src].append(e)
        object.__setattr__(self, "_out", tuple(tuple(es) for es in out))
        eps: list[list[int]] = [[] for _ in range(self.num_states)]
        for src, dst in self.epsilon:
            eps[src].append(dst)
        object.__setattr__(self, "_eps", tuple(tuple(ds) for ds in eps))

    @property
    def infinite(self) -> bool:
        """An infinite-horizon (Büchi or limit-deterministic Büchi) automaton."""
        return self.acceptance != "co-safe"

    def epsilon_targets(self, state: int) -> tuple[int, ...]:
        """The states an ε-edge leads to from `state` (empty outside an LDBA's initial part)."""
        return self._eps[state]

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
