"""Goal recombination (§3.2): conjunctions of mastered goals enter tracking.

A goal is *mastered* when it has been actively pursued at least `min_attempts` times (within the
recent window) and its recent success rate exceeds τ3. Every pair of mastered goals whose
literals do not contradict each other is conjoined — reach literals with reach literals, maintain
with maintain; a proposition that would appear in both keeps its reach literal — as long as the
result has at most `max_literals` literals, is new, and differs from both parts. The new goals
are tracked from then on (N(g) starts at 0) and face the same plausibility criteria.
"""

from __future__ import annotations

from collections.abc import Mapping

from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.plausibility import Verdict
from ltlx.taskgraph.goals import Goal


def mastered(tracker: GoalTracker, tau_mastered: float, min_attempts: int) -> list[int]:
    """Indices of mastered goals."""
    rate, attempts = tracker.success_rate(), tracker.attempts()
    return [k for k in range(len(tracker)) if attempts[k] >= min_attempts and rate[k] > tau_mastered]


def conjoin(a: Goal, b: Goal) -> Goal | None:
    """a ∧ b as one goal, or None where the literals contradict each other."""
    values: dict[str, bool] = {}
    for p, v in a.reach + a.maintain + b.reach + b.maintain:
        if values.setdefault(p, v) != v:
            return None
    reach = dict(a.reach) | dict(b.reach)
    maintain = {p: v for p, v in (dict(a.maintain) | dict(b.maintain)).items() if p not in reach}
    return Goal.of(reach=reach, maintain=maintain)


def recombine(
    tracker: GoalTracker,
    *,
    tau_mastered: float,
    min_attempts: int,
    max_literals: int,
    max_tracked: int,
    verdicts: Mapping[Goal, Verdict] | None = None,
) -> list[Goal]:
    """Add the conjunctions of mastered goals to `tracker`; returns the goals added.

    verdicts: if given, only mastered goals that are also plausible are combined.
    """
    chosen = mastered(tracker, tau_mastered, min_attempts)
    if verdicts is not None:
        chosen = [k for k in chosen if verdicts.get(tracker.goals[k]) is None or verdicts[tracker.goals[k]].plausible]
    added: list[Goal] = []
    for i, ka in enumerate(chosen):
        for kb in chosen[i + 1 :]:
            if len(tracker) >= max_tracked:
                return added
            a, b = tracker.goals[ka], tracker.goals[kb]
            g = conjoin(a, b)
            if g is None or g in (a, b) or len(g.reach) + len(g.maintain) > max_literals:
                continue
            if not g.reach or not g.fits(tracker.layout.space):
                continue
            if tracker.add(g, recombined=True):
                added.append(g)
    return added
