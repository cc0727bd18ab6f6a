"""Automaton → task graph (Algorithm 1, Table 1), as pure functions."""

from __future__ import annotations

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


def build_task_graph(automaton: Automaton, goal_space: GoalSpace = GoalSpace.FULL) -> TaskGraph:
    """Algorithm 1 with the goal-space filter of §3.1.

    - nodes are the automaton's states; l_n(n) is the disjunction of the guards of the edges
      entering n (self-loops included), `true` for the initial node;
    - an edge n → n' (n ≠ n') exists only where n has a self-loop (otherwise the agent cannot wait
      in n while working towards n', which no RL policy can guarantee);
    - l_e(e) is the set of Table 1 goals over every pair (self-loop cube, out-edge cube);
      goals that need a goal type outside `goal_space` are dropped, and an edge left with no goal
      is not plannable;
    - edges leaving goal or rejecting nodes are not built (the episode is over there); edges into
      rejecting nodes are kept with violation=True, for inspection only.
    """
    incoming: dict[int, list[Cube]] = {q: [] for q in range(automaton.num_states)}
    for e in automaton.edges:
        incoming[e.dst].extend(e.cubes)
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
        if loop is None:
            dropped.append(DroppedGoal(e.src, e.dst, None, f"state {e.src} has no self-loop"))
            continue
        candidates = sorted({edge_goal(s, o) for s in loop.cubes for o in e.cubes})
        kept = []
        for goal in candidates:
            if goal.fits(goal_space):
                kept.append(goal)
            else:
                outside = sorted(t.value for t in goal.types() - set(goal_space.types))
                dropped.append(DroppedGoal(e.src, e.dst, goal, f"needs {', '.join(outside)} (goal space {goal_space.value!r})"))
        if kept:
            edges.append(TaskEdge(e.src, e.dst, tuple(kept), violation=e.dst in automaton.rejecting))
    return TaskGraph(
        goal_space=goal_space,
        initial=automaton.initial,
        goal_nodes=automaton.accepting,
        rejecting=automaton.rejecting,
        nodes=tuple(nodes),
        edges=tuple(edges),
        dropped=tuple(dropped),
    )
