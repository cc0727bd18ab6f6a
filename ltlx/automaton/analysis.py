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

Infinite-horizon automata (`from_omega`) have state-based Büchi acceptance. Their `buchi` states
are the marked states on accepting cycles (Spot's `scc_info`: the state's SCC is accepting and
not trivial); no state ends the task (`accepting` is empty), and a state is rejecting when no
`buchi` state is reachable from it (over letters and ε-jumps): every run through it is rejected.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence

from ltlx.automaton.graph import reachable
from ltlx.automaton.ldba import limit_deterministic
from ltlx.automaton.model import Automaton
from ltlx.types import Edge
from ltlx.ltl.spot_backend import OmegaTranslation, TranslatedAutomaton


class NotLimitDeterministicError(ValueError):
    """Spot's Büchi automaton for the formula is neither deterministic nor semi-deterministic."""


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
    return frozenset(q for q in range(num_states) if not _has_cycle(reachable(succ, [q]), plain))


def dead_states(num_states: int, edges: list[tuple[int, int, bool]], accepting: frozenset[int]) -> frozenset[int]:
    """States from which no state in `accepting` is reachable."""
    succ: list[set[int]] = [set() for _ in range(num_states)]
    for src, dst, _ in edges:
        succ[src].add(dst)
    return frozenset(q for q in range(num_states) if not (reachable(succ, [q]) & accepting))


def canonical_order(
    num_states: int,
    initial: int,
    edges: tuple[Edge, ...],
    epsilon: Sequence[tuple[int, int]] = (),
    epsilon_key: Callable[[int], Hashable] | None = None,
) -> list[int]:
    """States in breadth-first order from `initial`, each state's successors taken in the order of
    their edge labels (sorted cubes). Edges of a deterministic state have distinct labels, so this
    order is a function of the automaton's structure alone, not of Spot's numbering. ε-successors
    (an LDBA's jumps) come after a state's letter successors, ordered by `epsilon_key`."""
    out: dict[int, list[Edge]] = {q: [] for q in range(num_states)}
    for e in edges:
        out[e.src].append(e)
    jumps: dict[int, list[int]] = {q: [] for q in range(num_states)}
    for src, dst in epsilon:
        jumps[src].append(dst)
    order, seen = [initial], {initial}
    for q in order:
        targets = [e.dst for e in sorted(out[q], key=lambda e: e.cubes)]
        targets += sorted(jumps[q], key=epsilon_key) if epsilon_key is not None else sorted(jumps[q])
        for t in targets:
            if t not in seen:
                seen.add(t)
                order.append(t)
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


def from_omega(t: OmegaTranslation, *, max_states: int = 5_000) -> Automaton:
    """The infinite-horizon automaton of a state-based Büchi translation, canonically numbered.

    Deterministic translations become `buchi` automata as they are; semi-deterministic ones
    become `ldba` automata (`ltlx.automaton.ldba`); anything else is NotLimitDeterministicError.
    """
    if t.deterministic:
        num_states, initial, edges = t.num_states, t.initial, t.edges
        epsilon: tuple[tuple[int, int], ...] = ()
        buchi = frozenset(q for q in range(t.num_states) if t.accepting[q])
        initial_part: frozenset[int] = frozenset()
        acceptance = "buchi"
    elif t.semi_deterministic:
        ldba = limit_deterministic(t.propositions, t.num_states, t.initial, t.edges, t.accepting, max_states=max_states)
        num_states, initial, edges, epsilon = ldba.num_states, ldba.initial, ldba.edges, ldba.epsilon
        buchi, initial_part, acceptance = ldba.buchi, ldba.initial_part, "ldba"
    else:
        raise NotLimitDeterministicError("Spot's Büchi automaton is neither deterministic nor limit-deterministic")
    out: dict[int, list[Edge]] = {q: [] for q in range(num_states)}
    for e in edges:
        out[e.src].append(e)

    def jump_key(q: int) -> Hashable:
        # What a jump target looks like from outside, independent of the numbering.
        return (q in buchi, tuple(sorted(e.cubes for e in out[q])))

    order = canonical_order(num_states, initial, edges, epsilon, jump_key)
    new_id = {old: new for new, old in enumerate(order)}
    renumbered = tuple(sorted((Edge(new_id[e.src], new_id[e.dst], e.cubes) for e in edges), key=lambda e: (e.src, e.dst)))
    jumps = tuple(sorted((new_id[a], new_id[b]) for a, b in epsilon))
    new_buchi = frozenset(new_id[q] for q in buchi)
    succ: list[set[int]] = [set() for _ in range(num_states)]
    for e in renumbered:
        succ[e.src].add(e.dst)
    for a, b in jumps:
        succ[a].add(b)
    rejecting = frozenset(q for q in range(num_states) if not (reachable(succ, [q]) & new_buchi))
    return Automaton(
        propositions=t.propositions,
        num_states=num_states,
        initial=0,
        edges=renumbered,
        accepting=frozenset(),
        rejecting=rejecting,
        acceptance=acceptance,
        buchi=new_buchi,
        epsilon=jumps,
        initial_part=frozenset(new_id[q] for q in initial_part),
    )


def strongly_connected(nodes: Sequence[int], succ: dict[int, set[int]]) -> list[frozenset[int]]:
    """The strongly connected components of a graph (iterative Tarjan), in discovery order."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    components: list[frozenset[int]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(sorted(succ.get(root, ()))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        component.add(w)
                        if w == node:
                            break
                    components.append(frozenset(component))
            elif child not in index:
                index[child] = low[child] = counter
                counter += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(succ.get(child, ())))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return components
