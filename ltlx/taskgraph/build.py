"""Automaton → task graph (Algorithm 1, Table 1), as pure functions."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ltlx.automaton.analysis import strongly_connected
from ltlx.automaton.dnf import simplify_dnf
from ltlx.automaton.model import Automaton, dnf_str
from ltlx.taskgraph.goals import Goal, GoalSpace
from ltlx.taskgraph.model import DroppedGoal, TaskEdge, TaskGraph, TaskNode
from ltlx.types import Cube, Literal


def edge_goal(self_cube: Cube, out_cube: Cube) -> Goal:
    """Table 1: the goal that moves along `out_cube` while staying on `self_cube` meanwhile.

    Per proposition p (rows: self-edge, columns: out-edge; ∅ = not mentioned):

        self \\ out |  p            !p            ∅
        p          |  maintain(p)  reach(!p)     maintain(p)
        !p         |  reach(p)     maintain(!p)  maintain(!p)
        ∅          |  reach(p)     reach(!p)     -
    """
    # Cubes are sorted by proposition, so reach literals come out sorted; this runs for every
    # (self cube, out cube) pair of every compiled hypothesis, hence the plain loops.
    on_self, on_out = dict(self_cube), dict(out_cube)
    reach: list[Literal] = []
    maintain: list[Literal] = []
    for p, v in out_cube:
        if on_self.get(p, not v) != v:
            reach.append((p, v))
        else:
            maintain.append((p, v))
    maintain.extend((p, v) for p, v in self_cube if p not in on_out)
    maintain.sort()
    return Goal.trusted(tuple(reach), tuple(maintain))


def exclusive_goal(goal: Goal, group_of: Mapping[str, int]) -> Goal | None:
    """`goal` where at most one proposition of each exclusive group holds at a time (`group_of`
    maps a proposition to its group): None when the goal needs two of one group at once, which
    no label satisfies (positive literals meet at the goal's last step, since maintain literals
    hold there too); otherwise the same goal without the literals the others imply: reach(!q)
    beside reach(p), and maintain(!q) beside maintain(p), for p and q of one group.

    A reach(!q) implied by a maintain(p) alone stays: it holds from the first step, and the goal
    without it would ask for nothing to happen."""
    if not _possible(goal.reach + goal.maintain, group_of):
        return None
    reached = {group_of[p] for p, v in goal.reach if v and p in group_of}
    kept = {group_of[p] for p, v in goal.maintain if v and p in group_of}
    reach = tuple(lit for lit in goal.reach if lit[1] or group_of.get(lit[0]) not in reached)
    maintain = tuple(lit for lit in goal.maintain if lit[1] or group_of.get(lit[0]) not in kept)
    if len(reach) == len(goal.reach) and len(maintain) == len(goal.maintain):
        return goal
    return Goal.trusted(reach, maintain)


def build_task_graph(
    automaton: Automaton, goal_space: GoalSpace = GoalSpace.FULL, exclusive: Sequence[Sequence[str]] = ()
) -> TaskGraph:
    """Algorithm 1 with the goal-space filter of §3.1, and the env's exclusive propositions.

    - nodes are the automaton's states; l_n(n) is the disjunction of the guards of the edges
      entering n (self-loops included), `true` for the initial node;
    - an edge n → n' (n ≠ n') exists only where n has a self-loop (otherwise the agent cannot wait
      in n while working towards n', which no RL policy can guarantee);
    - l_e(e) is the set of Table 1 goals over every pair (self-loop cube, out-edge cube);
      goals that need a goal type outside `goal_space` are dropped, and an edge left with no goal
      is not plannable;
    - edges leaving goal or rejecting nodes are not built (the episode is over there); edges into
      rejecting nodes are kept with violation=True, for inspection only;
    - `exclusive`: groups of propositions of which the env's labels make at most one true (ZoneEnv's
      zones never overlap). Goals are read under that fact (`exclusive_goal`): a goal no label can
      satisfy is dropped, and literals implied by the others are left out. Without it a three-zone
      patrol's edges ask for reach(!blue & green), which `strengthen_goals` hands the policy as
      reach(green) ∧ maintain(!blue): a detour round every blue zone that the task never asked for.
      GCRL-LTL and DeepLTL prune their automata to ZoneEnv's possible labels the same way.

    Infinite-horizon automata (`automaton.infinite`) get the same nodes and edges, with what a
    lasso needs on top (`_infinite_parts`): edges leave accepting nodes too (nothing ends the
    task), every accepting node with a self-loop gets a *stay* edge n → n whose goals maintain a
    self-loop cube, an LDBA's ε-jumps become goal-less ε-edges, and the edges on cycles through
    accepting nodes are marked.
    """
    group_of = {p: k for k, group in enumerate(exclusive) for p in group}
    incoming: dict[int, list[Cube]] = {q: [] for q in range(automaton.num_states)}
    for e in automaton.edges:
        incoming[e.dst].extend(e.cubes)
    for src, dst in automaton.epsilon:
        # A jump reads no letter: the run arrives in dst with the label that brought it to src.
        incoming[dst].extend(((),) if src == automaton.initial else incoming[src])
    nodes = []
    for q in range(automaton.num_states):
        cubes = ((),) if q == automaton.initial else simplify_dnf(incoming[q])
        nodes.append(TaskNode(id=q, label_cubes=cubes, label=dnf_str(cubes)))

    edges: list[TaskEdge] = []
    dropped: list[DroppedGoal] = []
    for e in automaton.edges:
        if e.src == e.dst or e.src in automaton.accepting or e.src in automaton.rejecting:
            continue
        loop = automaton.self_loop(e.src)
        waits = () if loop is None else loop.cubes
        if group_of:
            waits = tuple(c for c in waits if _possible(c, group_of))
            if not waits:
                # Transient: every label the env can give leaves the state at once, so the agent
                # never waits there and the next label alone picks the edge. Its edges ask for
                # their labels with nothing to keep meanwhile; planners price the ones the
                # entering labels take by themselves at 0 (`forced.ForcedEdges`).
                waits = ((),)
        elif loop is None:
            dropped.append(DroppedGoal(e.src, e.dst, None, f"state {e.src} has no self-loop"))
            continue
        candidates = [edge_goal(s, o) for s in waits for o in e.cubes]
        kept = _kept_goals(e.src, e.dst, candidates, goal_space, group_of, dropped)
        if kept:
            edges.append(TaskEdge(e.src, e.dst, tuple(kept), violation=e.dst in automaton.rejecting))
    if not automaton.infinite:
        return TaskGraph(
            goal_space=goal_space,
            initial=automaton.initial,
            goal_nodes=automaton.accepting,
            rejecting=automaton.rejecting,
            nodes=tuple(nodes),
            edges=tuple(edges),
            dropped=tuple(dropped),
            exclusive=_groups(exclusive),
        )
    edges, cycle_edges = _infinite_parts(automaton, goal_space, group_of, edges, dropped)
    return TaskGraph(
        goal_space=goal_space,
        initial=automaton.initial,
        goal_nodes=frozenset(),
        rejecting=automaton.rejecting,
        nodes=tuple(nodes),
        edges=edges,
        dropped=tuple(dropped),
        acceptance=automaton.acceptance,
        accepting_nodes=automaton.buchi,
        accepting_cycle_edges=cycle_edges,
        exclusive=_groups(exclusive),
    )


def _possible(literals: Cube, group_of: Mapping[str, int]) -> bool:
    """Some label with at most one proposition of each group true satisfies the conjunction."""
    positive = [group_of[p] for p, v in literals if v and p in group_of]
    return len(positive) == len(set(positive))


def _groups(exclusive: Sequence[Sequence[str]]) -> tuple[tuple[str, ...], ...]:
    return tuple(sorted(tuple(sorted(group)) for group in exclusive))


def _kept_goals(
    src: int, dst: int, candidates: list[Goal], goal_space: GoalSpace, group_of: Mapping[str, int], dropped: list[DroppedGoal]
) -> list[Goal]:
    """The distinct candidates, read under the exclusive groups (`exclusive_goal`), that fit the
    goal space, in sorted order; the others are recorded in `dropped`."""
    readable = set(candidates)
    if group_of:
        readable = set()
        for goal in sorted(set(candidates)):
            read = exclusive_goal(goal, group_of)
            if read is None:
                together = sorted(p for p, v in goal.reach + goal.maintain if v and p in group_of)
                dropped.append(DroppedGoal(src, dst, goal, f"needs {' and '.join(together)} at once, which the env never labels"))
            else:
                readable.add(read)
    kept = []
    for goal in sorted(readable):
        if goal.fits(goal_space):
            kept.append(goal)
        else:
            outside = sorted(t.value for t in goal.types() - set(goal_space.types))
            dropped.append(DroppedGoal(src, dst, goal, f"needs {', '.join(outside)} (goal space {goal_space.value!r})"))
    return kept


def stay_goal(loop_cube: Cube) -> Goal:
    """The goal of staying on one self-loop cube: maintain its literals (nothing to reach)."""
    return Goal.trusted((), tuple(sorted(loop_cube)))


def _infinite_parts(
    automaton: Automaton, goal_space: GoalSpace, group_of: Mapping[str, int], edges: list[TaskEdge], dropped: list[DroppedGoal]
) -> tuple[tuple[TaskEdge, ...], frozenset[tuple[int, int]]]:
    """Add stay and ε-edges to the letter edges, and find the edges on accepting cycles.

    An edge lies on an accepting cycle when both its ends are in one strongly connected component
    of the plannable edges (stays and ε-edges included) that holds an accepting node; a stay edge
    is an accepting cycle by itself."""
    for q in sorted(automaton.buchi):
        loop = automaton.self_loop(q)
        if loop is None:
            continue
        kept = _kept_goals(q, q, [stay_goal(c) for c in loop.cubes], goal_space, group_of, dropped)
        if kept:
            edges.append(TaskEdge(q, q, tuple(kept), violation=False))
    for src, dst in automaton.epsilon:
        edges.append(TaskEdge(src, dst, (), violation=dst in automaton.rejecting, epsilon=True))
    edges.sort(key=lambda e: (e.src, e.dst))
    succ: dict[int, set[int]] = {q: set() for q in range(automaton.num_states)}
    for e in edges:
        if not e.violation:
            succ[e.src].add(e.dst)
    component = {q: k for k, comp in enumerate(strongly_connected(range(automaton.num_states), succ)) for q in comp}
    accepting_components = {component[q] for q in automaton.buchi}
    # Letter self-loops are never edges, so an edge with both ends in one component is on a cycle.
    cycle_edges = frozenset(
        (e.src, e.dst) for e in edges
        if not e.violation and component[e.src] == component[e.dst] and component[e.src] in accepting_components
    )  # fmt: skip
    return tuple(edges), cycle_edges
