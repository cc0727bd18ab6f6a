"""Semantic accepting/rejecting states of a deterministic, complete Büchi automaton (pure).

Why not read acceptance marks: Spot may mark transient states and SCC-leaving edges
(`baselines.md` §6.1 #4), so "carries a mark" does not mean "the task is done".

* A state q is **accepting** when every infinite word is accepted from q. The automaton is
  deterministic and complete, so every infinite path from q is the run of some word; q is
  accepting iff no reachable cycle avoids Büchi edges, i.e. the graph of non-Büchi edges
  restricted to the states reachable from q is acyclic.
* A state is **rejecting** when no accepting state is reachable from it. For a co-safe formula
  this is exactly "the language from here is empty": a word is accepted iff it has a good prefix,
  and a good prefix ends in an accepting state.
"""

from __future__ import annotations

from ltlx.automaton.model import Automaton
from ltlx.types import Edge
from ltlx.ltl.spot_backend import TranslatedAutomaton


def _reachable(succ: list[set[int]], start: int) -> set[int]:
    seen, stack = {start}, [start]
    while stack:
        for t in succ[stack.pop()]:
            if t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


def _has_cycle(nodes: set[int], succ: list[set[int]]) -> bool:
    """Is there a cycle in the graph `succ` restricted to `nodes`? (iterative three-colour DFS)"""
    colour = dict.fromkeys(nodes, 0)  # 0 new, 1 on stack, 2 done
    for root in nodes:
        if colour[root]:
            continue
        stack = [(root, iter(sorted(succ[root] & nodes)))]
        colour[root] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                colour[node] = 2
                stack.pop()
            elif colour[child] == 1:
                return True
            elif colour[child] == 0:
                colour[child] = 1
                stack.append((child, iter(sorted(succ[child] & nodes))))
    return False


def universal_states(num_states: int, edges: list[tuple[int, int, bool]]) -> frozenset[int]:
    """States from which every infinite path visits Büchi edges infinitely often."""
    succ: list[set[int]] = [set() for _ in range(num_states)]
    plain: list[set[int]] = [set() for _ in range(num_states)]
    for src, dst, buchi in edges:
        succ[src].add(dst)
        if not buchi:
            plain[src].add(dst)
    return frozenset(q for q in range(num_states) if not _has_cycle(_reachable(succ, q), plain))


def dead_states(num_states: int, edges: list[tuple[int, int, bool]], accepting: frozenset[int]) -> frozenset[int]:
    """States from which no state in `accepting` is reachable."""
    succ: list[set[int]] = [set() for _ in range(num_states)]
    for src, dst, _ in edges:
        succ[src].add(dst)
    return frozenset(q for q in range(num_states) if not (_reachable(succ, q) & accepting))


def canonical_order(num_states: int, initial: int, edges: tuple[Edge, ...]) -> list[int]:
    """States in breadth-first order from `initial`, each state's successors taken in the order of
    their edge labels (sorted cubes). Edges of a deterministic state have distinct labels, so this
    order is a function of the automaton's structure alone, not of Spot's numbering."""
    out: dict[int, list[Edge]] = {q: [] for q in range(num_states)}
    for e in edges:
        out[e.src].append(e)
    order, seen = [initial], {initial}
    for q in order:
        for e in sorted(out[q], key=lambda e: e.cubes):
            if e.dst not in seen:
                seen.add(e.dst)
                order.append(e.dst)
    return order + [q for q in range(num_states) if q not in seen]


def from_translation(t: TranslatedAutomaton) -> Automaton:
    """Plain automaton with canonical state numbers and semantic accepting/rejecting states.

    Why renumber: Spot's state numbers depend on process history (its BDD variable order and
    formula identities), so the same formula could get different node ids in different runs.
    """
    order = canonical_order(t.num_states, t.initial, t.edges)
    new_id = {old: new for new, old in enumerate(order)}
    renumbered = sorted(
        ((Edge(new_id[e.src], new_id[e.dst], e.cubes), b) for e, b in zip(t.edges, t.buchi, strict=True)),
        key=lambda pair: (pair[0].src, pair[0].dst),
    )
    edges = tuple(e for e, _ in renumbered)
    triples = [(e.src, e.dst, b) for e, b in renumbered]
    accepting = universal_states(t.num_states, triples)
    rejecting = dead_states(t.num_states, triples, accepting)
    return Automaton(
        propositions=t.propositions,
        num_states=t.num_states,
        initial=0,
        edges=edges,
        accepting=accepting,
        rejecting=rejecting,
    )
