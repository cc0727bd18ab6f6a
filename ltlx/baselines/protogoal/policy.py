"""Proto-goal RL on LTL tasks: follow the task graph greedily, one edge at a time.

Proto-goal RL learns a single-goal policy π(s, g) and no planner. To evaluate it on an LTL suite,
`ProtoGoalTaskPolicy` walks the formula's task graph (compiled by eval in the run's goal space)
with this rule, per sub-env:

1. Advance the automaton on the label of the state the sub-env is in (the first state counts).
   A goal node ends the task (accepted), a rejecting node too (violated).
2. When the automaton has just moved (or the episode just started, or the current edge timed
   out), pick the out-edge of the current node to pursue: over every non-violation out-edge
   e = (n, n′), n′ ≠ n, and every goal g of l_e(e), take the (edge, goal) whose goal — strengthened
   at the current label exactly as in training (`strengthen_goals`) — has the highest value
   V(s, g) of the low-level critic at the current state s (ties: the task graph's edge order).
   This is one-step greedy: no path costs, no look-ahead, no pruning by plausibility.
3. Act greedily with π(s, g) for the picked goal. If the automaton stays at n for
   `edge_step_budget` steps, that (edge, goal) is excluded at n and the pick is redone; when every
   choice is excluded the exclusions are cleared once per node visit. An automaton move — along
   the picked edge or any other — clears the exclusions and re-picks.
4. With no non-violation out-edge left the task ends (no_plan); the policy keeps acting with the
   last goal, and eval decides when the episode stops.

Rules 1–4 are a `Pursuit` (the LTL explorer's controller) with `greedy_edge_planner` as its
planner and exclusions that last one node visit (`exclusions="node"`): the `GreedyEdgePursuit`
style of the explorer's `PursuitTaskPolicy`.

`load_task_policy(run_dir, device)` reads the run's `policy.pt` (the same file format as the
LTL explorer's: agent, goal layout, explorer statistics and settings).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from ltlx.explorer.agent_values import goal_values
from ltlx.explorer.explorer import Explorer
from ltlx.explorer.policy import PursuitTaskPolicy, SubEnvPursuit, load_run_task_policy
from ltlx.explorer.pursuit import Event, Planner, Pursuit, PursuitStep
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge, TaskGraph
from ltlx.taskgraph.plan import EdgeWeight, Plan, PlanStep, unit_weight

Choice = tuple[int, int, Goal]
"""(src, dst, edge goal) of the task graph."""


def greedy_choice(choices: list[Choice], values: np.ndarray) -> Choice | None:
    """The choice with the highest value (the first among equals); None if there are none."""
    if not choices:
        return None
    return choices[int(np.argmax(np.asarray(values, dtype=np.float64)))]


def greedy_edge_planner(values: Callable[[list[Goal]], np.ndarray]) -> Planner:
    """Rule 2 as a `Pursuit` planner: a one-edge plan along the best-valued (edge, goal) out of
    the node. `values(goals)` scores goals at the sub-env's current state; an infinite weight
    marks an excluded (timed-out) choice."""

    def plan(graph: TaskGraph, node: int, weight: EdgeWeight) -> Plan | None:
        options: list[tuple[TaskEdge, Goal]] = [
            (e, g) for e in graph.out_edges(node) if not e.violation and e.dst != node
            for g in e.goals if weight(e, g) != math.inf
        ]  # fmt: skip
        if not options:
            return None
        choice = greedy_choice([(e.src, e.dst, g) for e, g in options], values([g for _, g in options]))
        assert choice is not None
        src, dst, goal = choice
        return Plan(nodes=(src, dst), steps=(PlanStep(src, dst, goal, weight(graph.edge(src, dst), goal)),))

    return plan


class GreedyEdgePursuit:
    """Method protogoal: rules 1–4 as a `PursuitStyle`. Every fresh pick (any step but CONTINUE
    with a goal) sets the goal vector, strengthened at the state it was picked in."""

    method = "protogoal"

    def __init__(self, explorer: Explorer) -> None:
        self.explorer = explorer

    def values(self, obs: np.ndarray, goals: list[Goal], label: frozenset[str]) -> np.ndarray:
        """V(s, g) of the low-level critic for each goal, strengthened at `label` as in training."""
        pursued = [self.explorer.policy_goal(g, label) for g in goals]
        vecs = self.explorer.layout.encode_many(g for g in pursued if g is not None)
        return goal_values(self.explorer.agent, np.repeat(np.asarray(obs)[None], len(goals), axis=0), vecs)

    def start(self, compiled: CompiledFormula, env: SubEnvPursuit, edge_step_budget: int) -> tuple[Pursuit, EdgeWeight]:
        planner = greedy_edge_planner(lambda goals: self.values(env.obs, goals, env.label))
        return Pursuit(compiled, edge_step_budget=edge_step_budget, planner=planner, exclusions="node"), unit_weight

    def refresh(self, previous: PursuitStep | None, step: PursuitStep) -> bool:
        return step.event is not Event.CONTINUE


class ProtoGoalTaskPolicy(PursuitTaskPolicy):
    """Greedy edge-by-edge pursuit of any formula's task graph with a single-goal policy: a
    `PursuitTaskPolicy` in the `GreedyEdgePursuit` style."""

    def __init__(self, explorer: Explorer, **metadata: Any) -> None:
        """`metadata`: `PursuitTaskPolicy`'s keywords (edge_step_budget, env_step, seed, run)."""
        super().__init__(explorer, GreedyEdgePursuit(explorer), **metadata)


def load_task_policy(run_dir: str | os.PathLike[str], device: str | torch.device = "cpu") -> ProtoGoalTaskPolicy:
    """The greedy task policy of a trained `protogoal` run (its latest `policy.pt`)."""
    return load_run_task_policy(run_dir, ProtoGoalTaskPolicy, device, kind="a protogoal")
