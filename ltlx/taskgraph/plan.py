"""Shortest paths on a task graph (networkx Dijkstra) under caller-given edge weights."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx

from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge, TaskGraph

EdgeWeight = Callable[[TaskEdge, Goal], float]
"""Weight of traversing `edge` by pursuing `goal` (≥ 0; math.inf prunes it)."""


def unit_weight(edge: TaskEdge, goal: Goal) -> float:
    return 1.0


@dataclass(frozen=True, slots=True)
class PlanStep:
    src: int
    dst: int
    goal: Goal
    """The cheapest goal of l_e(src, dst), the one to pursue."""
    weight: float


@dataclass(frozen=True, slots=True)
class Plan:
    nodes: tuple[int, ...]
    steps: tuple[PlanStep, ...]

    @property
    def cost(self) -> float:
        return sum(s.weight for s in self.steps)


def shortest_path(graph: TaskGraph, start: int | None = None, weight: EdgeWeight = unit_weight) -> Plan | None:
    """The cheapest path from `start` (default: the initial node) to any goal node, or None.

    Violation edges and goals of infinite weight are never used. Each edge's weight is that of its
    cheapest goal (l_e is a disjunction: pursuing any one goal traverses the edge). Ties are broken
    deterministically (lower node ids, then goal order).
    """
    origin = graph.initial if start is None else start
    if origin in graph.goal_nodes:
        return Plan(nodes=(origin,), steps=())
    g = nx.DiGraph()
    g.add_nodes_from(sorted(n.id for n in graph.nodes))
    best: dict[tuple[int, int], tuple[float, Goal]] = {}
    for e in sorted(graph.edges, key=lambda e: (e.src, e.dst)):
        if e.violation:
            continue
        options = [(weight(e, goal), goal) for goal in e.goals]
        options = [(w, goal) for w, goal in options if not math.isinf(w)]
        if not options:
            continue
        w, goal = min(options, key=lambda t: t[0])
        if w < 0 or math.isnan(w):
            raise ValueError(f"edge weight must be >= 0, got {w} for {e.src}->{e.dst} {goal}")
        best[(e.src, e.dst)] = (w, goal)
        g.add_edge(e.src, e.dst, weight=w)
    sink = ("goal",)
    g.add_node(sink)
    for n in sorted(graph.goal_nodes):
        g.add_edge(n, sink, weight=0.0)
    try:
        _, path = nx.single_source_dijkstra(g, origin, sink, weight="weight")
    except nx.NetworkXNoPath:
        return None
    nodes = tuple(path[:-1])
    steps = tuple(PlanStep(a, b, best[(a, b)][1], best[(a, b)][0]) for a, b in zip(nodes, nodes[1:], strict=False))
    return Plan(nodes=nodes, steps=steps)
