"""Edges of an infinite task's graph that the automaton takes by itself (pure).

Table 1 builds an edge's goals from its source's self-loop. In an infinite task an accepting node
is often entered on a label its self-loop cannot hold in a world where at most one proposition is
true at a time (ZoneEnv: zones never overlap) — `GF a & GF b` enters its accepting node on b, and
the self-loop needs a & b — so the node is left at once, by whichever edge the label picks, and
the goal Table 1 wrote on that edge (`reach(!a) ∧ maintain(b)`) says little. `ForcedEdges` tells
planners which edges need no move:

- out of the current node: the automaton takes the edge on the current label (a stay: its goal
  holds now);
- out of a later node: it does so for every label the node can be entered with (its incoming
  guards — an ε-jump's target those of its source — restricted to the world's possible labels).

Such an edge costs 0; a stay that does not hold (now, or on every entry) costs ∞; every other edge
is the caller's to price (`with_forced_edges`). The ZoneEnv oracle and GCRL-LTL's planner assume
one proposition at a time (spec §2.2); ltlx takes the possible labels from the label patterns it
observed in training (`ltlx.explorer.goal_stats.GoalTracker.observed_labels`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence

from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge
from ltlx.taskgraph.plan import EdgeWeight
from ltlx.types import Cube

__all__ = ["ForcedEdges", "single_proposition_labels", "with_forced_edges"]


def single_proposition_labels(propositions: Iterable[str]) -> tuple[frozenset[str], ...]:
    """The labels of a world where at most one proposition holds: none, or exactly one."""
    return (frozenset(),) + tuple(frozenset({p}) for p in sorted(propositions))


class ForcedEdges:
    """Which edges of `compiled`'s graph need no move, in a world whose labels are `possible`."""

    def __init__(self, compiled: CompiledFormula, possible: Sequence[frozenset[str]]) -> None:
        self.compiled = compiled
        self.possible = tuple(possible)
        a = compiled.automaton
        cubes: dict[int, list[Cube]] = {q: [] for q in range(a.num_states)}
        for e in a.edges:
            cubes[e.dst].extend(e.cubes)
        for src, dst in a.epsilon:
            cubes[dst].extend(cubes[src])
        self.entries: dict[int, tuple[frozenset[str], ...]] = {
            q: tuple(lab for lab in self.possible if any(all((p in lab) == v for p, v in c) for c in cs)) if cs else self.possible
            for q, cs in cubes.items()
        }
        """Per node, the possible labels it can be entered with (every one for a node nothing enters)."""

    def needs_no_move(self, edge: TaskEdge, goal: Goal, label: frozenset[str]) -> bool:
        """With this label: a stay's goal holds, or the automaton takes the edge by itself."""
        if edge.stay:
            return all((p in label) == v for p, v in goal.maintain)
        return not edge.epsilon and self.compiled.automaton.step(edge.src, label) == edge.dst

    def cost(self, edge: TaskEdge, goal: Goal, node: int, label: frozenset[str]) -> float | None:
        """0 for an edge that needs no move, ∞ for a stay that may not hold, None otherwise
        (`node`, `label`: where the pursuit is now)."""
        entries = (frozenset(label),) if edge.src == node else self.entries[edge.src]
        if entries and all(self.needs_no_move(edge, goal, lab) for lab in entries):
            return 0.0
        return math.inf if edge.stay else None


def with_forced_edges(forced: ForcedEdges | None, weigh: EdgeWeight, where: Callable[[], tuple[int, frozenset[str]]]) -> EdgeWeight:
    """`weigh`, with `forced`'s verdicts first: 0 for an edge that needs no move, ∞ for a stay that
    may not hold (`where()`: the pursuit's node and current label when it plans). `forced` None:
    `weigh` itself."""
    if forced is None:
        return weigh

    def weight(edge: TaskEdge, goal: Goal) -> float:
        node, label = where()
        fixed = forced.cost(edge, goal, node, label)
        return weigh(edge, goal) if fixed is None else fixed

    return weight
