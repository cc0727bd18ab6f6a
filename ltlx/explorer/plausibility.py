"""Plausibility of goals and edge goals (§3.2 "Goal Pruning", Algorithm 2's pruning step).

A tracked goal g is plausible when it is

- observed:     N(g) > 0;
- reachable:    max over sampled buffer states of V_seek(s, g) > τ1;
- controllable: on gap(g) = E_s[V_seek(s, g)] − E_s[−V_avoid(s, g)] (s over the same states):
                gap(g) > τ2 by default ("gap-above"), or gap(g) < τ2 as the paper prints it
                ("as-printed"; with V_avoid ≤ 0, a goal the agent is forced into whether it seeks
                it or not has gap ≈ 0, so the printed inequality would keep exactly those).

Before the first LSPI fit (and for goals recombined since the last fit) reachability and
controllability are unknown and do not prune. With `min_positives` k > 0 they also stay unknown
for a goal whose condition held in fewer than k of the fit's sampled transitions: a GVF fitted
without a positive example reads 0 everywhere, which says the goal was not sampled, not that it
cannot be brought about.

An edge goal G (a conjunction of reach and maintain literals) is implausible when its whole
condition (with `edge_observed: reach`, its reach part) was never observed (from label-pattern
counts, so any conjunction can be checked), or
when some tracked goal whose condition is part of G's is unobserved, unreachable, or
uncontrollable without being *passive* — holding in at least `passive_fraction` of visited states
(reach(!J), maintain(!Y)): such a goal needs no control to be satisfied, so it is kept out of
hypotheses but does not prune edges.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ltlx.explorer.config import EDGE_OBSERVED_RULES
from ltlx.explorer.goal_stats import GoalTracker, condition, sub_condition
from ltlx.taskgraph.goals import Goal


@dataclass(frozen=True, slots=True)
class GvfSummary:
    """What one LSPI fit says about each goal it covered, over the fit's sampled states."""

    step: int
    reach_value: Mapping[Goal, float]
    """max_s V_seek(s, g)."""
    seek_mean: Mapping[Goal, float]
    """E_s[V_seek(s, g)]."""
    forced_mean: Mapping[Goal, float]
    """E_s[−V_avoid(s, g)]."""
    positives: Mapping[Goal, int] = field(default_factory=dict)
    """Sampled transitions whose next state satisfied g's condition (the cumulant's positive
    examples); a goal missing here counts as having enough of them."""

    @staticmethod
    def from_values(
        step: int, goals: Sequence[Goal], v_seek: np.ndarray, v_avoid: np.ndarray, positives: Sequence[int] | None = None
    ) -> GvfSummary:
        """v_seek, v_avoid: (n, G) values at n sampled states (clipped to [0, 1] and [-1, 0] here);
        positives: (G,) positive examples per goal among the fit's transitions."""
        seek = np.clip(v_seek, 0.0, 1.0)
        forced = -np.clip(v_avoid, -1.0, 0.0)
        return GvfSummary(
            step=step,
            reach_value={g: float(seek[:, k].max()) for k, g in enumerate(goals)},
            seek_mean={g: float(seek[:, k].mean()) for k, g in enumerate(goals)},
            forced_mean={g: float(forced[:, k].mean()) for k, g in enumerate(goals)},
            positives={} if positives is None else {g: int(n) for g, n in zip(goals, positives, strict=True)},
        )


@dataclass(frozen=True, slots=True)
class Verdict:
    goal: Goal
    count: int
    observed: bool
    reachable: bool | None
    """None: no GVF for this goal yet."""
    controllable: bool | None
    passive: bool
    reach_value: float
    gap: float
    unsampled: bool = False
    """The last fit had fewer than `min_positives` positive examples of it, so reachability and
    controllability are unknown; such a goal is hypothesised only as a precondition sequence's target."""
    fit_positives: int | None = None
    """Positive examples of it among the last fit's transitions (None: no fit, or one that did not count them)."""

    @property
    def unevidenced(self) -> bool:
        """Judged on no positive evidence: never observed, or by a fit that held no example of it."""
        return not self.observed or self.fit_positives == 0

    @property
    def plausible(self) -> bool:
        """All three criteria (unknown ones pass): may enter hypotheses and recombination."""
        return self.observed and self.reachable is not False and self.controllable is not False

    @property
    def edge_ok(self) -> bool:
        """Does not prune an edge whose goal contains it (passive goals need no control)."""
        return self.observed and self.reachable is not False and (self.controllable is not False or self.passive)

    def failure(self, for_edge: bool) -> str:
        """Why it is implausible ('' if it is not)."""
        if not self.observed:
            return f"{self.goal} unobserved (N = 0)"
        if self.reachable is False:
            return f"{self.goal} unreachable (max V_seek {self.reach_value:.3f})"
        if self.controllable is False and not (for_edge and self.passive):
            return f"{self.goal} uncontrollable (gap {self.gap:.3f})"
        return ""


@dataclass(frozen=True, slots=True)
class PlausibilityRules:
    tau_reachable: float
    tau_controllable: float
    controllable_rule: str = "gap-above"
    passive_fraction: float = 0.5
    mastered_controllable: bool = False
    """A goal whose condition is that of a proven goal (recent pursuits succeed above tau_proven,
    over at least min_attempts) is controllable whatever the GVF gap says: the record shows the
    agent brings the condition about when it tries."""
    tau_proven: float = 0.7
    min_attempts: int = 5
    min_positives: int = 0
    """A fit judges reachability and controllability only of goals with at least this many positive
    examples among its transitions; the others stay unknown (0: every fitted goal is judged)."""


def judge(tracker: GoalTracker, summary: GvfSummary | None, rules: PlausibilityRules) -> dict[Goal, Verdict]:
    """A verdict for every tracked goal."""
    holding = tracker.fraction_holding()
    proven: set[tuple[tuple[str, bool], ...]] = set()
    if rules.mastered_controllable:
        rate, attempts = tracker.success_rate(), tracker.attempts()
        proven = {condition(g) for k, g in enumerate(tracker.goals) if attempts[k] >= rules.min_attempts and rate[k] > rules.tau_proven}
    verdicts = {}
    for k, g in enumerate(tracker.goals):
        reachable = controllable = None
        reach_value = gap = float("nan")
        unsampled = False
        if summary is not None and g in summary.reach_value:
            reach_value = summary.reach_value[g]
            gap = summary.seek_mean[g] - summary.forced_mean[g]
            unsampled = summary.positives.get(g, rules.min_positives) < rules.min_positives
            if not unsampled:
                reachable = reach_value > rules.tau_reachable
                if rules.controllable_rule == "as-printed":
                    controllable = gap < rules.tau_controllable
                else:
                    controllable = gap > rules.tau_controllable
                controllable = controllable or condition(g) in proven
        verdicts[g] = Verdict(
            goal=g,
            count=int(tracker.counts[k]),
            observed=bool(tracker.counts[k] > 0),
            reachable=reachable,
            controllable=controllable,
            passive=bool(holding[k] >= rules.passive_fraction),
            reach_value=reach_value,
            gap=gap,
            unsampled=unsampled,
            fit_positives=summary.positives.get(g) if summary is not None and g in summary.reach_value else None,
        )
    return verdicts


def edge_goal_failure(
    goal: Goal, tracker: GoalTracker, verdicts: Mapping[Goal, Verdict], observed: str = "condition", *, unevidenced_allowed: bool = False
) -> str:
    """Why edge goal `goal` is implausible, or '' if it is plausible. `unevidenced_allowed`: a goal
    whose every reach literal lacks positive evidence (never observed, or `Verdict.unevidenced`
    as a goal of its own) is not implausible for that alone, and such verdicts are passed over;
    those that evidence judged still prune. A goal that also asks to bring about a literal that
    has been achieved, at once with the unevidenced one (everything of a task in one step), keeps
    its failure: nothing suggests its parts can come together.

    observed: what of the edge goal must have been seen together. "condition": its whole condition,
    reach and maintain literals at once. "reach": its reach literals at once; each maintain literal
    is judged as a goal of its own (§3.2: "if the goals on each edge satisfy the above properties"),
    and a tracked conjunction that joins a maintain literal to others is not asked to have been
    observed. Under "condition" an edge such as reach(facing_door) ∧ maintain(holding_key) stays
    pruned until the agent has once stood at the door with the key, which is what pursuing that
    edge would bring about."""
    if observed not in EDGE_OBSERVED_RULES:
        raise ValueError(f"observed: expected one of {', '.join(EDGE_OBSERVED_RULES)}, got {observed!r}")
    # A stay goal (maintain literals only) has no reach literal to lack evidence: it is judged as usual.
    if unevidenced_allowed and not (goal.reach and all(_unevidenced(lit, tracker, verdicts) for lit in goal.reach)):
        unevidenced_allowed = False
    parts = [goal]
    if observed == "reach" and goal.reach and goal.maintain:
        parts = [Goal.trusted(goal.reach, ())] + [Goal.trusted((), (lit,)) for lit in goal.maintain]
    for part in parts:
        if not unevidenced_allowed and not tracker.condition_observed(part):
            lits = " & ".join(p if v else f"!{p}" for p, v in condition(part))
            return f"condition {lits} never observed"
    kept = set(goal.maintain)
    for h, verdict in verdicts.items():
        if not sub_condition(h, goal):
            continue
        spans_maintain = observed == "reach" and len(condition(h)) > 1 and bool(kept & set(condition(h)))
        if (spans_maintain and not verdict.observed) or (unevidenced_allowed and verdict.unevidenced):
            continue
        why = verdict.failure(for_edge=True)
        if why:
            return why
    return ""


def _unevidenced(literal: tuple[str, bool], tracker: GoalTracker, verdicts: Mapping[Goal, Verdict]) -> bool:
    """Reaching `literal` alone has no positive evidence: never observed, or an unevidenced verdict."""
    alone = Goal.trusted((literal,), ())
    verdict = verdicts.get(alone)
    return not tracker.condition_observed(alone) if verdict is None else verdict.unevidenced
