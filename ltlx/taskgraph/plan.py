"""Planning on a task graph (networkx Dijkstra) under caller-given edge weights.

- `shortest_path` (co-safe tasks): the cheapest path to any goal node.
- `lasso_path` (infinite-horizon tasks): the cheapest *lasso* — a prefix to an accepting node and
  a cycle back to it — costing prefix + `loop_weight` × cycle. Both are weighted the same way
  (`weighted_graph`: an edge costs its cheapest goal's weight), so a learned value map plans both.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx

from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge, TaskGraph

EdgeWeight = Callable[[TaskEdge, Goal], float]
"""Weight of traversing `edge` by pursuing `goal` (≥ 0; math.inf prunes it)."""

EPSILON_GOAL = Goal((), ())
"""The goal recorded on an ε-step: a jump needs nothing from the environment."""


def unit_weight(edge: TaskEdge, goal: Goal) -> float:
    return 1.0


@dataclass(frozen=True, slots=True)
class PlanStep:
    src: int
    dst: int
    goal: Goal
    """The cheapest goal of l_e(src, dst), the one to pursue (a stay step's maintain goal;
    `EPSILON_GOAL` on an ε-step)."""
    weight: float
    epsilon: bool = False
    """An LDBA's ε-jump: taken at once, by choice, without an env step."""

    @property
    def stay(self) -> bool:
        """Remain in accepting node src (= dst), keeping `goal`: an accepting visit every step."""
        return self.src == self.dst


@dataclass(frozen=True, slots=True)
class Plan:
    nodes: tuple[int, ...]
    steps: tuple[PlanStep, ...]
    loop: int | None = None
    """Lassos: the index in `steps` where the cycle starts; the cycle is steps[loop:], pursued round
    and round. None for a path that ends (co-safe)."""
    loop_weight: float = 1.0
    """How much the cycle's weight counts in `cost`."""

    @property
    def cost(self) -> float:
        if self.loop is None:
            return sum(s.weight for s in self.steps)
        return sum(s.weight for s in self.steps[: self.loop]) + self.loop_weight * sum(s.weight for s in self.steps[self.loop :])

    @property
    def prefix(self) -> tuple[PlanStep, ...]:
        return self.steps if self.loop is None else self.steps[: self.loop]

    @property
    def cycle(self) -> tuple[PlanStep, ...]:
        return () if self.loop is None else self.steps[self.loop :]


def weighted_graph(graph: TaskGraph, weight: EdgeWeight) -> tuple[nx.DiGraph, dict[tuple[int, int], PlanStep]]:
    """The plannable edges as a weighted digraph, and the step each edge stands for.

    Violation edges and goals of infinite weight are never used; each edge weighs its cheapest goal
    (l_e is a disjunction: pursuing any one goal traverses the edge; ties: goal order). ε-edges
    weigh 0 and call no weight (their cost is that of what follows the jump). Stay edges are
    self-loops of the digraph (only `lasso_path` reads them).
    """
    g = nx.DiGraph()
    g.add_nodes_from(sorted(n.id for n in graph.nodes))
    best: dict[tuple[int, int], PlanStep] = {}
    for e in sorted(graph.edges, key=lambda e: (e.src, e.dst)):
        if e.violation:
            continue
        if e.epsilon:
            best[(e.src, e.dst)] = PlanStep(e.src, e.dst, EPSILON_GOAL, 0.0, epsilon=True)
            g.add_edge(e.src, e.dst, weight=0.0)
            continue
        options = [(weight(e, goal), goal) for goal in e.goals]
        options = [(w, goal) for w, goal in options if not math.isinf(w)]
        if not options:
            continue
        w, goal = min(options, key=lambda t: t[0])
        if w < 0 or math.isnan(w):
            raise ValueError(f"edge weight must be >= 0, got {w} for {e.src}->{e.dst} {goal}")
        best[(e.src, e.dst)] = PlanStep(e.src, e.dst, goal, w)
        g.add_edge(e.src, e.dst, weight=w)
    return g, best


def shortest_path(graph: TaskGraph, start: int | None = None, weight: EdgeWeight = unit_weight) -> Plan | None:
    """The cheapest path from `start` (default: the initial node) to any goal node, or None.

    Violation edges and goals of infinite weight are never used. Each edge's weight is that of its
    cheapest goal (l_e is a disjunction: pursuing any one goal traverses the edge). Ties are broken
    deterministically (lower node ids, then goal order).
    """
    origin = graph.initial if start is None else start
    if origin in graph.goal_nodes:
        return Plan(nodes=(origin,), steps=())
    g, best = weighted_graph(graph, weight)
    sink = ("goal",)
    g.add_node(sink)
    for n in sorted(graph.goal_nodes):
        g.add_edge(n, sink, weight=0.0)
    try:
        _, path = nx.single_source_dijkstra(g, origin, sink, weight="weight")
    except nx.NetworkXNoPath:
        return None
    nodes = tuple(path[:-1])
    steps = tuple(best[(a, b)] for a, b in zip(nodes, nodes[1:], strict=False))
    return Plan(nodes=nodes, steps=steps)


def lasso_path(graph: TaskGraph, start: int | None = None, weight: EdgeWeight = unit_weight, *, loop_weight: float = 1.0) -> Plan | None:
    """The cheapest lasso from `start` (default: the initial node), or None if no accepting cycle
    is reachable over plannable edges.

    For every accepting node a: prefix(a) = the cheapest path start → a; cycle(a) = the cheaper of
    a's stay edge (a one-step cycle: an accepting visit every step) and the cheapest path
    a → … → a through at least one other node. The lasso minimises prefix(a) + loop_weight ×
    cycle(a); ties go to the lower node id, a stay before a longer cycle. GCRL-LTL plans its Büchi
    loops this way with loop_weight 5 (its OMEGA).
    """
    if loop_weight < 0 or math.isnan(loop_weight):
        raise ValueError(f"loop_weight must be >= 0, got {loop_weight}")
    origin = graph.initial if start is None else start
    g, best = weighted_graph(graph, weight)
    if origin not in g:
        return None
    reach, paths = nx.single_source_dijkstra(g, origin, weight="weight")
    loopless = g.copy()
    loopless.remove_edges_from(list(nx.selfloop_edges(loopless)))
    choice: tuple[float, int, tuple[int, ...], tuple[int, ...]] | None = None
    for a in sorted(graph.accepting_nodes):
        if a not in reach:
            continue
        cycle = _cheapest_cycle(loopless, best, a)
        if cycle is None:
            continue
        cost = reach[a] + loop_weight * cycle[0]
        if choice is None or cost < choice[0]:
            choice = (cost, a, tuple(paths[a]), cycle[1])
    if choice is None:
        return None
    _, a, prefix, loop = choice
    prefix_steps = [best[(u, v)] for u, v in zip(prefix, prefix[1:], strict=False)]
    loop_steps = [best[(u, v)] for u, v in zip(loop, loop[1:], strict=False)]
    return Plan(nodes=prefix + loop[1:], steps=tuple(prefix_steps + loop_steps), loop=len(prefix_steps), loop_weight=loop_weight)


def _cheapest_cycle(loopless: nx.DiGraph, best: dict[tuple[int, int], PlanStep], a: int) -> tuple[float, tuple[int, ...]] | None:
    """(weight, nodes a … a) of the cheapest cycle through `a`: its stay edge (in `best`) or a
    longer one (Dijkstra on the graph without stay edges, `loopless`)."""
    options: list[tuple[float, int, tuple[int, ...]]] = []
    if (a, a) in best:
        options.append((best[(a, a)].weight, 0, (a, a)))
    dist, paths = nx.single_source_dijkstra(loopless, a, weight="weight")
    back = [(dist[u] + best[(u, a)].weight, u) for u in loopless.predecessors(a) if u in dist]
    if back:
        w, u = min(back)
        options.append((w, 1, tuple(paths[u]) + (a,)))
    if not options:
        return None
    w, _, nodes = min(options)
    return w, nodes
