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
planner and exclusions that last one node visit (`exclusions="node"`).

`load_task_policy(run_dir, device)` reads the run's `policy.pt` (the same file format as the
LTL explorer's: agent, goal layout, explorer statistics and settings).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlx.explorer.agent_values import goal_values
from ltlx.explorer.explorer import Explorer
from ltlx.explorer.policy import POLICY_NAME, load_explorer
from ltlx.explorer.pursuit import Event, Planner, Pursuit, PursuitStep
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge, TaskGraph
from ltlx.taskgraph.plan import EdgeWeight, Plan, PlanStep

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


@dataclass
class SubEnvPursuit:
    """One sub-env's episode: its pursuit, the state it is in, and the goal vector the policy acts on."""

    pursuit: Pursuit
    obs: np.ndarray
    label: frozenset[str]
    goal_vec: np.ndarray
    """Kept across episodes: a task that ends at once keeps acting with the previous goal."""
    last: PursuitStep = field(init=False)
    fresh: bool = True
    """reset() has read the current state already; the next act() must not advance on it."""


class ProtoGoalTaskPolicy:
    """Greedy edge-by-edge pursuit of any formula's task graph with a single-goal policy."""

    method = "protogoal"

    def __init__(
        self, explorer: Explorer, *, edge_step_budget: int | None = None, env_step: int = 0, seed: int = 0, run: str = ""
    ) -> None:
        self.env_step, self.seed, self.run = env_step, seed, run
        self.explorer = explorer
        self.agent = explorer.agent
        self.layout = explorer.layout
        self.edge_step_budget = edge_step_budget or explorer.config.edge_step_budget
        self.envs: dict[int, SubEnvPursuit] = {}

    @property
    def last(self) -> Mapping[int, PursuitStep]:
        """Each started sub-env's latest pursuit step."""
        return {i: env.last for i, env in self.envs.items()}

    def values(self, obs: np.ndarray, goals: list[Goal], label: frozenset[str]) -> np.ndarray:
        """V(s, g) of the low-level critic for each goal, strengthened at `label` as in training."""
        pursued = [self.explorer.policy_goal(g, label) for g in goals]
        vecs = self.layout.encode_many(g for g in pursued if g is not None)
        return goal_values(self.agent, np.repeat(np.asarray(obs)[None], len(goals), axis=0), vecs)

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: Any) -> None:
        previous = self.envs.get(i)
        goal_vec = previous.goal_vec if previous is not None else np.zeros(self.layout.dim, dtype=np.float32)
        label = self.explorer.labels.read(label_i)
        # The planner scores goals at the state `env` is in when it (re)plans; `env` is bound below.
        planner = greedy_edge_planner(lambda goals: self.values(env.obs, goals, env.label))
        pursuit = Pursuit(compiled, edge_step_budget=self.edge_step_budget, planner=planner, exclusions="node")
        env = SubEnvPursuit(pursuit=pursuit, obs=np.asarray(obs_i), label=label, goal_vec=goal_vec)
        self.envs[i] = env
        self._record(env, pursuit.reset(label))

    def _record(self, env: SubEnvPursuit, step: PursuitStep) -> None:
        """Keep `step`; a fresh pick (anything but CONTINUE with a goal) sets the goal vector,
        strengthened at the state where it was picked."""
        env.last = step
        if step.goal is not None and step.event is not Event.CONTINUE:
            goal = self.explorer.policy_goal(step.goal, env.label)
            assert goal is not None
            env.goal_vec = self.layout.encode(goal)

    def current_goal(self, i: int) -> Goal | None:
        return self.envs[i].last.goal if i in self.envs else None

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Greedy low-level actions for every sub-env's current edge goal."""
        n = len(obs)
        for i in range(n):
            env = self.envs.get(i)
            if env is None:
                continue
            if env.fresh:
                env.fresh = False
            elif not env.last.done:
                env.obs, env.label = np.asarray(obs[i]), self.explorer.labels.read(labels[i])
                self._record(env, env.pursuit.step(env.label))
        zeros = np.zeros(self.layout.dim, dtype=np.float32)
        goals = np.stack([self.envs[i].goal_vec if i in self.envs else zeros for i in range(n)])
        return self.agent.act(obs, goals, explore=False, step=0)


def load_task_policy(run_dir: str | os.PathLike[str], device: str | torch.device = "cpu") -> ProtoGoalTaskPolicy:
    """The greedy task policy of a trained `protogoal` run (its latest `policy.pt`)."""
    path = Path(run_dir) / POLICY_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} has no {POLICY_NAME}: is it a protogoal training run that reached a checkpoint?")
    explorer, payload = load_explorer(path, device)
    return ProtoGoalTaskPolicy(explorer, env_step=int(payload["step"]), seed=int(payload.get("seed", 0)), run=Path(run_dir).name)
