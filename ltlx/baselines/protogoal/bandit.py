"""Proto-goal RL's high level: a bandit over plausible goals (Bagaria & Schaul 2023, as the seed paper uses it).

The goal manager is the LTL explorer's (tracking, N(g), novelty, R(g), LSPI plausibility,
recombination) and so is the low-level learner; only the high level differs. Instead of
hypothesising LTL formulas, `ProtoGoalBandit.start_task` draws **one** goal per pursuit:

- candidates: the tracked goals the explorer's hypothesis sampler would use (plausible, with a
  reach literal, observed at least once — `HypothesisSampler.candidates`), minus those whose
  (strengthened) goal is already decided at the current state (reward ≠ 0 there);
- p(g) ∝ u(g) = R(g) + novel(g), clipped at 0, uniform if all are 0 (`sampling_probabilities`,
  the first draw of Algorithm 3's `draw_goals`);
- no candidate: reach(p) for a proposition p false now, drawn uniformly (as the explorer's
  fallback), reach(!p) if every proposition holds.

The drawn goal (strengthened like the explorer's edge goals when `strengthen_goals` is on) is
pursued directly by the low-level policy until its reward is non-zero (+1: accepted, −1: a
maintain literal broke: violated) or `edge_step_budget` steps pass (timeout). There is no formula,
task graph, queue or best-of-5 pick. Each pursuit is logged to hypotheses.csv like a hypothesis
(template `protogoal`, formula = the goal, nodes = edges = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlx.explorer.explorer import Explorer, Task
from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.hypotheses import draw_goals, sampling_probabilities
from ltlx.explorer.pursuit import Event, PursuitStep
from ltlx.taskgraph.goals import Goal, GoalSpace
from ltlx.taskgraph.plan import unit_weight

TEMPLATE = "protogoal"
GOAL_TERMINAL = frozenset({Event.ACCEPTED, Event.VIOLATED, Event.TIMEOUT})


@dataclass(frozen=True, slots=True)
class GoalStep(PursuitStep):
    """A `PursuitStep` of a single-goal pursuit: a timeout ends it too."""

    @property
    def done(self) -> bool:
        return self.event in GOAL_TERMINAL


class GoalPursuit:
    """Pursue one goal until its reward is non-zero or the step budget runs out (the `Pursuit`
    interface the training loop drives: reset / step → PursuitStep, `node`, `replans`,
    `upcoming`)."""

    node = 0
    replans = 0

    def upcoming(self, label: frozenset[str], weigh: object = unit_weight) -> None:
        """One goal has no step after it."""
        return None

    def __init__(self, goal: Goal, *, step_budget: int) -> None:
        if step_budget < 1:
            raise ValueError("step_budget must be >= 1")
        self.goal = goal
        self.step_budget = step_budget
        self.steps = 0

    def _judge(self, label: frozenset[str]) -> GoalStep:
        r = self.goal.reward(label)
        if r > 0:
            return GoalStep(Event.ACCEPTED, 0, None, None)
        if r < 0:
            return GoalStep(Event.VIOLATED, 0, None, None)
        if self.steps >= self.step_budget:
            return GoalStep(Event.TIMEOUT, 0, None, None)
        return GoalStep(Event.STARTED if self.steps == 0 else Event.CONTINUE, 0, self.goal, None)

    def reset(self, label: frozenset[str], weigh: object = unit_weight) -> GoalStep:
        self.steps = 0
        return self._judge(frozenset(label))

    def step(self, label: frozenset[str], weigh: object = unit_weight) -> GoalStep:
        self.steps += 1
        return self._judge(frozenset(label))


@dataclass(frozen=True, slots=True)
class GoalTarget:
    """What a Proto-goal task pursues, with the fields hypotheses.csv logs."""

    id: int
    goal: Goal
    step: int
    fallback: bool = False
    template: str = TEMPLATE
    attempts: int = 1
    pruned_edges: int = 0
    nodes: int = 0
    edges: int = 0

    @property
    def formula(self) -> str:
        return str(self.goal)

    @property
    def goals(self) -> tuple[Goal, ...]:
        return (self.goal,)


def candidate_goals(explorer: Explorer, names: frozenset[str]) -> list[int]:
    """Indices into the tracker of the goals the bandit may draw at a state labelled `names`."""
    tracker = explorer.tracker
    out = []
    for k in explorer.sampler.candidates(tracker, explorer.verdicts):
        goal = explorer.policy_goal(tracker.goals[k], names)
        if goal is not None and goal.reward(names) == 0:
            out.append(k)
    return out


def goal_distribution(tracker: GoalTracker, candidates: list[int]) -> np.ndarray:
    """p(g) ∝ u(g) = R(g) + novel(g) over `candidates` (u clipped at 0; uniform if all 0)."""
    return sampling_probabilities(tracker.utility()[candidates])


def draw_goal(tracker: GoalTracker, candidates: list[int], rng: np.random.Generator) -> int:
    """One tracker index drawn ∝ u(g): Algorithm 3's first draw (`draw_goals` with l_max = 1)."""
    probs = goal_distribution(tracker, candidates)
    (k,) = draw_goals(probs, tracker.novelty()[candidates], np.inf, 1, rng)
    return candidates[k]


def fallback_goal(names: frozenset[str], propositions: tuple[str, ...], space: GoalSpace, rng: np.random.Generator) -> Goal:
    """reach(p) for p false now, drawn uniformly; reach(!p) for any p if all hold."""
    free = [p for p in propositions if p not in names]
    if free:
        return Goal.of(reach={free[int(rng.integers(len(free)))]: True})
    goal = Goal.of(reach={propositions[int(rng.integers(len(propositions)))]: False})
    if not goal.fits(space):
        raise RuntimeError(f"every proposition holds and goal space {space.value!r} has no reach(!p) goals")
    return goal


class ProtoGoalBandit:
    """The injected high level (`Explorer(high_level=...)`): one desirability-sampled goal per task."""

    def start_task(self, explorer: Explorer, env: int, obs: np.ndarray, label: np.ndarray, rng: np.random.Generator, step: int) -> Task:
        names = explorer.labels.names(label)
        cands = candidate_goals(explorer, names)
        if cands:
            goal, fallback = explorer.tracker.goals[draw_goal(explorer.tracker, cands, rng)], False
        else:
            goal, fallback = fallback_goal(names, explorer.layout.propositions, explorer.layout.space, rng), True
        policy_goal = explorer.policy_goal(goal, names)
        assert policy_goal is not None
        target = GoalTarget(id=explorer.new_hypothesis_id(), goal=goal, step=step, fallback=fallback)
        pursuit = GoalPursuit(policy_goal, step_budget=explorer.config.edge_step_budget)
        task = Task(hypothesis=target, pursuit=pursuit, last=pursuit.reset(names), started=step, obs=obs, label=names)  # type: ignore[arg-type]
        task.policy_goal = policy_goal
        return task

