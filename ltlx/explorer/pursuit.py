"""Pursuing a task graph one edge at a time, with replanning (§3.2, Figure 1).

A `Pursuit` holds one compiled formula's automaton state and the current plan. Every label the
environment produces advances the automaton; the pursuit then reports what happened and which goal
the low-level policy should pursue next:

- the automaton stayed put → keep the current edge goal (its step counter grows);
- it moved along the plan → next edge of the plan;
- it reached a goal node → ACCEPTED; a rejecting node → VIOLATED (both end the task);
- it moved somewhere unplanned → replan from there (OFF_PLAN; with `exclude_deviations` the edge
  it left is excluded as a timed-out one is);
- the current edge used up its step budget → that (edge, goal) is excluded for the rest of the
  episode and the pursuit replans (TIMEOUT); when nothing plannable is left, the exclusions are
  cleared once, so a temporarily unlucky edge can be retried.

The automaton reads the label of the *first* state too (LTL is evaluated on the state sequence
s0 s1 ...), so a robot that starts inside a zone has already seen that proposition.

Edge weights come from the caller (`weigh`) at each (re)planning, so the same pursuit serves the
explorer during training and `ltlx eval` with a trained agent's values. The planner is pluggable
too: Proto-goal RL's evaluation plans one greedy edge at a time (`ltlx.baselines.protogoal.policy`);
a plan used up without reaching a goal node is replanned from where it ended (EDGE_DONE), and
`exclusions="node"` keeps timed-out edges excluded only until the automaton next moves.

**Infinite-horizon tasks** (`task_graph.infinite`) are planned as lassos (`lasso_path` by
default): a prefix to an accepting node and a cycle through it. Nothing ends such a task but a
rejecting sink (VIOLATED) or running out of plans (NO_PLAN):

- the cycle is followed round and round: after its last edge the pursuit continues with its first
  (EDGE_DONE), so every lap is one more accepting visit (`visits` counts them); where the label the
  agent is in moves the automaton on at once, by another edge than the planned one, the pursuit
  replans there and then (an accepting node left at once, e.g. after b in `GF a & GF b`);
- a *stay* step (remain in an accepting node, keeping its self-loop) has no step budget: every
  step spent there is an accepting visit; leaving the node is a deviation and replans (the goal
  is the stay edge's maintain goal; `stay_as_reach` gives the reach form a policy may act on);
- an ε-step of an LDBA is taken at once, when the pursuit reaches its source: the jump is the
  pursuit's own choice, it reads no label. If the jumped run is rejected later (FG a: the robot
  left a), the pursuit falls back to the run that never jumped — the LDBA's deterministic
  initial part, followed alongside (`base`) — and replans from there (OFF_PLAN).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Literal

from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge, TaskGraph
from ltlx.taskgraph.plan import EdgeWeight, Plan, PlanStep, lasso_path, shortest_path, unit_weight


class Event(enum.Enum):
    STARTED = "started"
    CONTINUE = "continue"
    EDGE_DONE = "edge_done"
    OFF_PLAN = "off_plan"
    TIMEOUT = "timeout"
    ACCEPTED = "accepted"
    VIOLATED = "violated"
    NO_PLAN = "no_plan"


TERMINAL_EVENTS = frozenset({Event.ACCEPTED, Event.VIOLATED, Event.NO_PLAN})

Planner = Callable[[TaskGraph, int, EdgeWeight], "Plan | None"]
"""(task graph, current node, edge weight) -> a plan from that node, or None."""


@dataclass(frozen=True, slots=True)
class PursuitStep:
    event: Event
    node: int
    """Automaton state after the label."""
    goal: Goal | None
    """The goal to pursue now (None once the task has ended)."""
    edge: tuple[int, int] | None
    """The planned edge that `goal` traverses."""

    @property
    def done(self) -> bool:
        return self.event in TERMINAL_EVENTS

    @property
    def stay(self) -> bool:
        """`goal` keeps the pursuit in an accepting node (a plan's stay step, the only self-loop
        a plan takes)."""
        return self.edge is not None and self.edge[0] == self.edge[1]


def stay_as_reach(goal: Goal) -> Goal:
    """A stay's goal with its positive maintain literals as reach literals: maintain(y & !j) becomes
    reach(y) ∧ maintain(!j). A goal that already has a reach part, or no positive maintain literal,
    is returned as it is."""
    positive = {p: True for p, v in goal.maintain if v}
    if goal.reach or not positive:
        return goal
    return Goal.of(reach=positive, maintain={p: v for p, v in goal.maintain if not v})


class Pursuit:
    """Plan-and-pursue controller for one episode of one formula."""

    def __init__(
        self,
        compiled: CompiledFormula,
        *,
        edge_step_budget: int = 200,
        planner: Planner | None = None,
        exclusions: Literal["episode", "node"] = "episode",
        max_retries: int | None = 1,
        exclude_deviations: bool = False,
    ) -> None:
        """`exclusions`: how long a timed-out (edge, goal) stays excluded: the rest of the episode,
        or until the automaton moves to another node. `max_retries`: how often, within that scope,
        the exclusions may be cleared when they leave nothing to plan (None: as often as needed,
        so the pursuit ends with NO_PLAN only where the task graph itself has no way on).
        `exclude_deviations`: an (edge, goal) whose pursuit moved the automaton elsewhere than the
        edge's end (it broke what the edge keeps) is excluded like a timed-out one. Otherwise a
        formula that lets the agent start over, such as F(a & (a U b)) whose run falls back to
        the start when a is lost on the way to b, is replanned along the same edge until the
        episode ends.
        `planner`: default `shortest_path` for co-safe task graphs, `lasso_path` for infinite ones."""
        if edge_step_budget < 1:
            raise ValueError("edge_step_budget must be >= 1")
        if exclusions not in ("episode", "node"):
            raise ValueError(f"exclusions must be 'episode' or 'node', got {exclusions!r}")
        if max_retries is not None and max_retries < 0:
            raise ValueError(f"max_retries must be >= 0 or None, got {max_retries}")
        self.max_retries = max_retries
        self.exclude_deviations = exclude_deviations
        self.compiled = compiled
        self.edge_step_budget = edge_step_budget
        self.infinite = compiled.task_graph.infinite
        self.planner: Planner = planner if planner is not None else (lasso_path if self.infinite else shortest_path)
        self.exclusions = exclusions
        self.node = compiled.automaton.initial
        self.base = self.node
        """The run that takes no ε-jump (an LDBA's initial part); equal to `node` until a jump."""
        self.visits = 0
        """Infinite tasks: labels after which the pursuit's node was an accepting node."""
        self.plan: Plan | None = None
        self.position = 0
        self.steps_on_edge = 0
        self.replans = 0
        self._excluded: set[tuple[int, int, Goal]] = set()
        self._retries = 0

    @property
    def current(self) -> tuple[TaskEdge | None, Goal | None]:
        if self.plan is None or self.position >= len(self.plan.steps):
            return None, None
        step = self.plan.steps[self.position]
        return self.compiled.task_graph.edge(step.src, step.dst), step.goal

    def upcoming(self, label: Iterable[str], weigh: EdgeWeight = unit_weight) -> PlanStep | None:
        """The step this pursuit will hand out after the current one, if the current edge ends at
        a state labelled `label` (the label the agent is expected to arrive with).

        The automaton first moves on by itself from the edge's end as far as that label takes it
        (an accepting node left at once, as in `GF a & GF b`, where the plan's own next edge is
        then never pursued); from where it rests, the plan's next step if the plan goes on from
        there (round a lasso's cycle again), else the first step of a plan made there with
        `weigh`, as the pursuit will replan; ε-steps are skipped (they read no label). None
        during a stay, where the task ends there (a goal node, a rejecting sink), or where
        nothing is planned."""
        if self.plan is None or self.position >= len(self.plan.steps) or self.plan.steps[self.position].stay:
            return None
        label = frozenset(label)
        graph, automaton = self.compiled.task_graph, self.compiled.automaton
        node = self.plan.steps[self.position].dst
        for _ in range(automaton.num_states):
            if node in graph.goal_nodes or node in graph.rejecting:
                return None
            moved = automaton.step(node, label)
            if moved == node:
                break
            node = moved
        k = self.position + 1
        if k >= len(self.plan.steps) and self.plan.loop is not None and self.plan.cycle:
            k = self.plan.loop
        steps = self.plan.steps[k:] if k < len(self.plan.steps) and self.plan.steps[k].src == node else ()
        if not steps:
            plan = self.planner(graph, node, weigh)
            steps = plan.steps if plan is not None else ()
        return next((step for step in steps if not step.epsilon), None)

    def reset(self, label: Iterable[str], weigh: EdgeWeight = unit_weight) -> PursuitStep:
        """Start an episode: read the first state's label, then plan."""
        self.node = self.compiled.automaton.initial
        self._excluded.clear()
        self._retries = 0
        self.replans = 0
        self.visits = 0
        self.node = self.base = self.compiled.automaton.step(self.node, label)
        ended = self._ended()
        result = ended if ended is not None else self._replan(Event.STARTED, weigh)
        return self._count(result)

    def step(self, label: Iterable[str], weigh: EdgeWeight = unit_weight) -> PursuitStep:
        """Advance on the label of the state just reached; `weigh` is used only if we replan."""
        if self.plan is None:
            raise RuntimeError("call reset() first")
        return self._count(self._advance(frozenset(label), weigh))

    def _count(self, step: PursuitStep) -> PursuitStep:
        if self.infinite and self.node in self.compiled.task_graph.accepting_nodes:
            self.visits += 1
        return step

    def _advance(self, label: frozenset[str], weigh: EdgeWeight) -> PursuitStep:
        automaton = self.compiled.automaton
        assert self.plan is not None
        previous = self.node
        jumped = self.base != previous
        self.node = automaton.step(previous, label)
        self.base = automaton.step(self.base, label) if jumped else self.node
        if jumped and self.node in automaton.rejecting and self.base not in automaton.rejecting:
            self.node = self.base  # the jump was premature: carry on from the run that did not take it
            return self._replan(Event.OFF_PLAN, weigh)
        ended = self._ended()
        if ended is not None:
            return ended
        planned = self.plan.steps[self.position]
        if self.node == previous:
            if planned.stay:
                return self._pursuing(Event.CONTINUE)
            self.steps_on_edge += 1
            if self.steps_on_edge >= self.edge_step_budget:
                self._excluded.add((planned.src, planned.dst, planned.goal))
                return self._replan(Event.TIMEOUT, weigh)
            return self._pursuing(Event.CONTINUE)
        if self.exclusions == "node":
            self._excluded.clear()
            self._retries = 0
        if self.node == planned.dst:
            self._next_step()
            if self.position >= len(self.plan.steps) or self._doomed(label):
                return self._replan(Event.EDGE_DONE, weigh)
            return self._pursuing(Event.EDGE_DONE)
        if self.exclude_deviations and not planned.stay and not planned.epsilon and previous == planned.src:
            self._excluded.add((planned.src, planned.dst, planned.goal))
        return self._replan(Event.OFF_PLAN, weigh)

    def _doomed(self, label: frozenset[str]) -> bool:
        """Infinite tasks: the label the agent is in now moves the automaton on from this node, and
        not along the next planned edge. An accepting node is often left at once (its self-loop
        needs two zones at a time, say), by whichever edge the label picks; a plan made before the
        label was known may have picked another, so it is made again now, with this label."""
        if not self.infinite or self.plan is None:
            return False
        step = self.plan.steps[self.position]
        if step.epsilon:
            return False
        nxt = self.compiled.automaton.step(self.node, label)
        return nxt != self.node and nxt != step.dst

    def _next_step(self) -> None:
        """Move on to the plan's next step; after a lasso's last step, back to its cycle's first."""
        assert self.plan is not None
        self.position += 1
        self.steps_on_edge = 0
        if self.position >= len(self.plan.steps) and self.plan.loop is not None and self.plan.cycle:
            self.position = self.plan.loop

    def replan(self, weigh: EdgeWeight) -> PursuitStep:
        """Plan again from the current node with fresh weights: for callers whose edge costs
        change as the agent moves (the ZoneEnv oracle's distances), after an edge is done."""
        if self.plan is None:
            raise RuntimeError("call reset() first")
        ended = self._ended()
        if ended is not None:
            return ended
        return self._replan(Event.EDGE_DONE, weigh)

    def _ended(self) -> PursuitStep | None:
        graph = self.compiled.task_graph
        if self.node in graph.goal_nodes:
            return self._finish(Event.ACCEPTED)
        if self.node in graph.rejecting:
            return self._finish(Event.VIOLATED)
        return None

    def _finish(self, event: Event) -> PursuitStep:
        self.plan = Plan(nodes=(self.node,), steps=())
        self.position = 0
        return PursuitStep(event, self.node, None, None)

    def _pursuing(self, event: Event) -> PursuitStep:
        assert self.plan is not None
        step = self.plan.steps[self.position]
        while step.epsilon and step.src == self.node:  # a jump is taken as soon as it is reached
            self.node = step.dst
            self._next_step()
            if self.position >= len(self.plan.steps):
                self.plan = Plan(nodes=(self.node,), steps=())
                self.position = 0
                return PursuitStep(Event.NO_PLAN, self.node, None, None)
            step = self.plan.steps[self.position]
        return PursuitStep(event, self.node, step.goal, (step.src, step.dst))

    def _replan(self, event: Event, weigh: EdgeWeight) -> PursuitStep:
        if event is not Event.STARTED:
            self.replans += 1

        def weight(edge: TaskEdge, goal: Goal) -> float:
            return math.inf if (edge.src, edge.dst, goal) in self._excluded else weigh(edge, goal)

        plan = self.planner(self.compiled.task_graph, self.node, weight)
        if plan is None and self._excluded and (self.max_retries is None or self._retries < self.max_retries):
            self._excluded.clear()
            self._retries += 1
            plan = self.planner(self.compiled.task_graph, self.node, weigh)
        self.position = 0
        self.steps_on_edge = 0
        if plan is None or not plan.steps:
            self.plan = Plan(nodes=(self.node,), steps=())
            return PursuitStep(Event.NO_PLAN, self.node, None, None)
        self.plan = plan
        return self._pursuing(event)
