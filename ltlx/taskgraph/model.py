"""The task graph of Definition 1 as frozen data."""

from __future__ import annotations

from dataclasses import dataclass, field

from ltlx.taskgraph.goals import Goal, GoalSpace
from ltlx.types import Cube


@dataclass(frozen=True, slots=True)
class TaskNode:
    id: int
    """Equal to the automaton state number."""
    label_cubes: tuple[Cube, ...]
    """l_n(n) in DNF: the disjunction of the guards of edges entering n (`true` for the initial node)."""
    label: str


@dataclass(frozen=True, slots=True)
class TaskEdge:
    src: int
    dst: int
    goals: tuple[Goal, ...]
    """l_e(e): the edge is traversed by achieving any one of these goals."""
    violation: bool
    """The edge leads into a rejecting state; kept for inspection, never used for planning."""
    epsilon: bool = False
    """An LDBA's ε-jump (infinite tasks): no goals, no env step; the policy takes it by choice."""

    @property
    def stay(self) -> bool:
        """A stay edge (infinite tasks): remain in accepting node `src` by keeping its self-loop,
        each step an accepting visit; its goals are maintain-only."""
        return self.src == self.dst


@dataclass(frozen=True, slots=True)
class DroppedGoal:
    src: int
    dst: int
    goal: Goal | None
    """None when the whole edge was skipped (its source has no self-loop)."""
    reason: str


@dataclass(frozen=True, slots=True)
class TaskGraph:
    """Co-safe task graphs end at a goal node. Infinite-horizon ones (`acceptance` buchi or ldba)
    have no goal nodes: their tasks are lassos — a path to an `accepting_nodes` node and a cycle
    through it (`accepting_cycle_edges`), pursued until the episode's horizon."""

    goal_space: GoalSpace
    initial: int
    goal_nodes: frozenset[int]
    rejecting: frozenset[int]
    nodes: tuple[TaskNode, ...]
    edges: tuple[TaskEdge, ...]
    dropped: tuple[DroppedGoal, ...]
    acceptance: str = "co-safe"
    accepting_nodes: frozenset[int] = frozenset()
    """Infinite tasks: the automaton's Büchi states on accepting cycles."""
    accepting_cycle_edges: frozenset[tuple[int, int]] = frozenset()
    """Infinite tasks: plannable edges (stay edges included) that lie on a cycle through an accepting node."""
    exclusive: tuple[tuple[str, ...], ...] = ()
    """The groups of the formula's propositions of which at most one holds at a time, under which
    the goals were read (`build.exclusive_goal`); () for Table 1's goals as they are."""
    _out: dict[int, tuple[TaskEdge, ...]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        out: dict[int, list[TaskEdge]] = {n.id: [] for n in self.nodes}
        for e in self.edges:
            out[e.src].append(e)
        object.__setattr__(self, "_out", {k: tuple(v) for k, v in out.items()})

    def node(self, node_id: int) -> TaskNode:
        for n in self.nodes:
            if n.id == node_id:
                return n
        raise KeyError(node_id)

    def out_edges(self, node_id: int) -> tuple[TaskEdge, ...]:
        return self._out.get(node_id, ())

    def edge(self, src: int, dst: int) -> TaskEdge | None:
        for e in self.out_edges(src):
            if e.dst == dst:
                return e
        return None

    @property
    def goals(self) -> frozenset[Goal]:
        """Every goal on a plannable (non-violation) edge."""
        return frozenset(g for e in self.edges if not e.violation for g in e.goals)

    @property
    def infinite(self) -> bool:
        return self.acceptance != "co-safe"

    def goal_reachable(self, start: int | None = None) -> bool:
        """A goal node (infinite tasks: a node of an accepting cycle) can be reached from `start`
        (default: the initial node) over plannable edges."""
        origin = self.initial if start is None else start
        targets = {n for edge in self.accepting_cycle_edges for n in edge} if self.infinite else self.goal_nodes
        seen, stack = {origin}, [origin]
        while stack:
            n = stack.pop()
            if n in targets:
                return True
            for e in self.out_edges(n):
                if not e.violation and e.dst not in seen:
                    seen.add(e.dst)
                    stack.append(e.dst)
        return False
