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

`load_task_policy(run_dir, device)` reads the run's `policy.pt` (the same file format as the
LTL explorer's: agent, goal layout, explorer statistics and settings).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlx.explorer.agent_values import goal_values
from ltlx.explorer.explorer import Explorer, as_label
from ltlx.explorer.policy import POLICY_NAME, load_explorer
from ltlx.explorer.pursuit import Event, PursuitStep
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal

Choice = tuple[int, int, Goal]
"""(src, dst, edge goal) of the task graph."""


def greedy_choice(choices: list[Choice], values: np.ndarray) -> Choice | None:
    """The choice with the highest value (the first among equals); None if there are none."""
    if not choices:
        return None
    return choices[int(np.argmax(np.asarray(values, dtype=np.float64)))]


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
        self.compiled: dict[int, CompiledFormula] = {}
        self.node: dict[int, int] = {}
        self.choice: dict[int, Choice | None] = {}
        self.steps_on_edge: dict[int, int] = {}
        self.excluded: dict[int, set[Choice]] = {}
        self.retried: dict[int, bool] = {}
        self.last: dict[int, PursuitStep] = {}
        self.goal_vec: dict[int, np.ndarray] = {}
        self.fresh: dict[int, bool] = {}

    def _names(self, label: Any) -> frozenset[str]:
        return as_label(label, self.layout.propositions)

    def values(self, obs: np.ndarray, goals: list[Goal], label: frozenset[str]) -> np.ndarray:
        """V(s, g) of the low-level critic for each goal, strengthened at `label` as in training."""
        pursued = [self.explorer.policy_goal(g, label) for g in goals]
        vecs = self.layout.encode_many(g for g in pursued if g is not None)
        return goal_values(self.agent, np.repeat(np.asarray(obs)[None], len(goals), axis=0), vecs)

    def choices(self, i: int) -> list[Choice]:
        graph = self.compiled[i].task_graph
        n = self.node[i]
        return [
            (e.src, e.dst, g) for e in graph.out_edges(n) if not e.violation and e.dst != n
            for g in e.goals if (e.src, e.dst, g) not in self.excluded[i]
        ]  # fmt: skip

    def _pick(self, i: int, obs: np.ndarray, label: frozenset[str], event: Event) -> None:
        options = self.choices(i)
        if not options and self.excluded[i] and not self.retried[i]:
            self.excluded[i].clear()
            self.retried[i] = True
            options = self.choices(i)
        self.steps_on_edge[i] = 0
        choice = greedy_choice(options, self.values(obs, [g for _, _, g in options], label)) if options else None
        self.choice[i] = choice
        if choice is None:
            self.last[i] = PursuitStep(Event.NO_PLAN, self.node[i], None, None)
            return
        self.last[i] = PursuitStep(event, self.node[i], choice[2], (choice[0], choice[1]))
        goal = self.explorer.policy_goal(choice[2], label)
        assert goal is not None
        self.goal_vec[i] = self.layout.encode(goal)

    def _ended(self, i: int) -> bool:
        graph = self.compiled[i].task_graph
        if self.node[i] in graph.goal_nodes:
            self.last[i] = PursuitStep(Event.ACCEPTED, self.node[i], None, None)
        elif self.node[i] in graph.rejecting:
            self.last[i] = PursuitStep(Event.VIOLATED, self.node[i], None, None)
        else:
            return False
        return True

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: Any) -> None:
        label = self._names(label_i)
        a = compiled.automaton
        self.compiled[i], self.node[i] = compiled, a.step(a.initial, label)
        self.excluded[i], self.retried[i], self.fresh[i] = set(), False, True
        self.goal_vec.setdefault(i, np.zeros(self.layout.dim, dtype=np.float32))
        if not self._ended(i):
            self._pick(i, np.asarray(obs_i), label, Event.STARTED)

    def _advance(self, i: int, obs: np.ndarray, label: frozenset[str]) -> None:
        previous = self.node[i]
        self.node[i] = self.compiled[i].automaton.step(previous, label)
        if self._ended(i):
            return
        if self.node[i] != previous:
            planned = self.choice[i]
            event = Event.EDGE_DONE if planned is not None and planned[1] == self.node[i] else Event.OFF_PLAN
            self.excluded[i], self.retried[i] = set(), False
            self._pick(i, obs, label, event)
            return
        self.steps_on_edge[i] += 1
        if self.steps_on_edge[i] >= self.edge_step_budget and self.choice[i] is not None:
            self.excluded[i].add(self.choice[i])  # type: ignore[arg-type]
            self._pick(i, obs, label, Event.TIMEOUT)
        else:
            self.last[i] = PursuitStep(Event.CONTINUE, self.node[i], self.last[i].goal, self.last[i].edge)

    def current_goal(self, i: int) -> Goal | None:
        return self.last[i].goal if i in self.last else None

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Greedy low-level actions for every sub-env's current edge goal."""
        n = len(obs)
        for i in range(n):
            if i not in self.compiled:
                continue
            if self.fresh[i]:  # the reset state was already read in reset()
                self.fresh[i] = False
            elif not self.last[i].done:
                self._advance(i, np.asarray(obs[i]), self._names(labels[i]))
        goals = np.stack([self.goal_vec.get(i, np.zeros(self.layout.dim, dtype=np.float32)) for i in range(n)])
        return self.agent.act(obs, goals, explore=False, step=0)


def load_task_policy(run_dir: str | os.PathLike[str], device: str | torch.device = "cpu") -> ProtoGoalTaskPolicy:
    """The greedy task policy of a trained `protogoal` run (its latest `policy.pt`)."""
    path = Path(run_dir) / POLICY_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} has no {POLICY_NAME}: is it a protogoal training run that reached a checkpoint?")
    explorer, payload = load_explorer(path, device)
    return ProtoGoalTaskPolicy(explorer, env_step=int(payload["step"]), seed=int(payload.get("seed", 0)), run=Path(run_dir).name)
