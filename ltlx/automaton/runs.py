"""Scoring an infinite-horizon task on a finite trace: accepting visits and rejecting sinks (pure).

A finite episode cannot satisfy or violate `GF a` for good, so infinite tasks are scored as
DeepLTL scores them: by the number of **accepting visits** within the horizon, and by whether a
**rejecting sink** was hit (a state from which no accepting cycle is reachable: `G !c` broken).

`AcceptingRuns` follows every run of the automaton on the trace at once. For a deterministic
Büchi automaton there is one run; an LDBA's runs differ in when (and whether) they take an
ε-jump, a choice that belongs to the policy. The score does not depend on the policy's choices:

- `visits` is the largest number of accepting visits of any run of the trace so far — a visit is
  one label after which the run is in a `buchi` state (the first state's label included, so an
  episode of T steps has at most T + 1) — counting runs that have since been rejected, as an
  episode that ends in a violation keeps the visits it made before;
- `dead` is true once every run is in a rejecting state: nothing more can be visited.

This is what a policy whose jumps are chosen in hindsight would score; a policy that jumps at
the right moment (DeepLTL's ε-action, ltlx's `Pursuit`) scores the same.
"""

from __future__ import annotations

from collections.abc import Iterable

from ltlx.automaton.model import Automaton

__all__ = ["AcceptingRuns"]


class AcceptingRuns:
    """The best accepting-visit count over all runs of one trace (module docstring)."""

    def __init__(self, automaton: Automaton) -> None:
        if not automaton.infinite:
            raise ValueError("accepting visits are defined for infinite-horizon automata only")
        self.automaton = automaton
        self.live: dict[int, int] = {}
        """Live (non-rejecting) state -> the most accepting visits of a run of the trace ending there."""
        self.best_dead = 0
        self.steps = 0
        """Labels read."""

    def _settle(self, counts: dict[int, int]) -> None:
        """Close `counts` under ε-jumps (a jump reads no label: the target is where the run is
        now, and a `buchi` target is visited now), then drop the rejected runs."""
        a = self.automaton
        frontier = list(counts)
        while frontier:
            state = frontier.pop()
            for target in a.epsilon_targets(state):
                value = counts[state] + (target in a.buchi)
                if value > counts.get(target, -1):
                    counts[target] = value
                    frontier.append(target)
        self.live = {}
        for state, value in counts.items():
            if state in a.rejecting:
                self.best_dead = max(self.best_dead, value)
            else:
                self.live[state] = value

    def start(self, label: Iterable[str]) -> None:
        """Read the first state's label from the initial state."""
        a = self.automaton
        self.best_dead, self.steps = 0, 1
        first = a.step(a.initial, label)
        self._settle({first: int(first in a.buchi)})

    def step(self, label: Iterable[str]) -> None:
        """Read the label of the state just reached."""
        a = self.automaton
        letter = frozenset(label)
        counts: dict[int, int] = {}
        for state, value in self.live.items():
            nxt = a.step(state, letter)
            v = value + (nxt in a.buchi)
            if v > counts.get(nxt, -1):
                counts[nxt] = v
        self.steps += 1
        self._settle(counts)

    @property
    def visits(self) -> int:
        return max(max(self.live.values(), default=0), self.best_dead)

    @property
    def dead(self) -> bool:
        """Every run is rejected (a rejecting sink was hit)."""
        return not self.live
