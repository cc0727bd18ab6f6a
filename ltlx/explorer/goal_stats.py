"""Goal tracking (§3.2): achievement counts N(g), novelty, reward relevance R(g), pursuit success.

Tracked goals start as every single-literal goal the goal space allows — reach(p), reach(!p),
maintain(p), maintain(!p) for each proposition p — and grow by recombination (conjunctions of
mastered goals, `ltlx.explorer.recombination`).

A goal's *condition* is the conjunction of all its literals, reach and maintain alike: goal g is
achieved in state s iff every literal of g holds in s's label (this is also the seek cumulant of
§3.2). So reach(l) and maintain(l) have the same counts and GVFs; they differ in how they are
pursued and credited.

- N(g): with count_mode "onset", how often g's condition became true (the first state of an
  episode counts when it holds); with "step", in how many visited states it held.
- novel(g) = 1 / N(g) (1 while N(g) = 0; such goals are unobserved, hence implausible anyway).
- R(g): the mean extrinsic env reward summed over the goal segments in which g was actively pursued.
- Pursuit success: when the low-level policy pursued an edge goal G, every tracked goal h whose
  reach literals are among G's reach literals and whose maintain literals are among G's maintain
  literals is credited with h's own outcome on the segment's labels: success iff h's R (§3.1)
  reached +1 before −1 (a maintain-only h: iff it was never violated in the segment). The last `success_window` outcomes give the recent success rate.
- Pursuit evidence (kept when `evidence_memory` > 0): the pursued goal's own outcome, keyed by the
  goal and the label pattern of the state the segment started in, as forgetting counts
  (successes, attempts), and the same counts over every start pattern (`pooled_evidence_of`);
  `ltlx.explorer.edge_values` turns them into an edge value's posterior.
- Preconditions (kept when `precondition_window` = k > 0): at every onset of a tracked goal g
  inside a pursued segment, the share of the k states before it (the segment's start state
  included) in which each tracked goal h held; `precondition_lifts` compares that with how often h
  holds anywhere, so what held shortly before g was achieved can be hypothesised before g.
- Counts by start literal (kept when `context_counts` is on): for every onset of a tracked goal g
  inside a pursued segment, one count for each literal that held in the segment's start state;
  `novelty_at` reads from them how often g has been brought about from states like a given one.

Label patterns (the exact set of true propositions) are counted too, so `condition_observed`
answers N > 0 for *any* conjunction, tracked or not (Figure 2: reach(a) ∧ reach(b) never observed).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from ltlx.ltl.formula import ap, to_spot
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, GoalType, goal_reward
from ltlx.types import Literal


def condition(goal: Goal) -> tuple[Literal, ...]:
    """All literals of `goal`, sorted: the state condition that achieves it."""
    return tuple(sorted(goal.reach + goal.maintain))


def condition_holds(cond: Iterable[Literal], label: Iterable[str]) -> bool:
    true = set(label)
    return all((p in true) == v for p, v in cond)


def sub_goal(h: Goal, g: Goal) -> bool:
    """h's reach literals ⊆ g's reach literals and h's maintain literals ⊆ g's maintain literals."""
    return set(h.reach) <= set(g.reach) and set(h.maintain) <= set(g.maintain)


def sub_condition(h: Goal, g: Goal) -> bool:
    """Every literal of h's condition is a literal of g's condition."""
    return set(condition(h)) <= set(condition(g))


def strengthen(goal: Goal, label: Iterable[str], space: GoalSpace) -> Goal:
    """`goal` with every reach literal that already holds in `label` turned into a maintain literal
    (where the goal space has that maintain type).

    The result is a sufficient condition for the original: keeping a literal that holds now
    makes it hold at the end. Table 1 gives reach(!b) wherever the self-loop leaves b free and
    the out-edge needs !b, so edge goals often carry several reach literals of which all but one
    hold already; hindsight relabelling only ever produces one reach literal plus maintain
    literals, so the strengthened goal is the one the low-level policy has learned.

    A goal whose reach literals all hold already is returned as it is: it is achieved here (R = 1),
    while maintain literals alone would make it a safety goal that never succeeds.
    """
    true = set(label)
    keep, moved = [], []
    for p, v in goal.reach:
        kind = GoalType.MAINTAIN_POS if v else GoalType.MAINTAIN_NEG
        (moved if (p in true) == v and kind in space.types else keep).append((p, v))
    if not moved or not keep:
        return goal
    return Goal.of(reach=keep, maintain=list(goal.maintain) + moved)


def pattern_codes(labels: np.ndarray) -> np.ndarray:
    """int64 (N,) bit codes of bool labels (N, P): bit k is proposition k."""
    labels = np.asarray(labels, dtype=bool)
    return labels.astype(np.int64) @ (1 << np.arange(labels.shape[-1], dtype=np.int64))


def segment_onsets(held: np.ndarray) -> np.ndarray:
    """bool (T - 1, G): which goals became achieved at each step after the first of a trajectory
    whose per-state achievement is `held` (bool (T, G)); its first state has no known past."""
    return held[1:] & ~held[:-1]


def literal_slots(label: np.ndarray) -> np.ndarray:
    """int (P,): the slot 2p + v of each proposition p's literal in bool label (P,), v = 1 if true."""
    label = np.asarray(label, dtype=bool)
    return 2 * np.arange(len(label)) + label.astype(np.int64)


def segment_outcomes(labels: np.ndarray, goals: list[Goal], layout: GoalLayout) -> np.ndarray:
    """int (len(goals),) 1/0: each goal's outcome on a segment's labels (bool (T, P), T >= 1): a goal
    with reach literals succeeds iff its R (§3.1) reached +1 before −1; a maintain-only goal
    succeeds iff it was never violated."""
    vecs = layout.encode_many(goals)
    reward, _ = goal_reward(labels[:, None, :], vecs[None, :, :], layout)  # (T, K)
    nonzero = reward != 0
    first = np.where(nonzero.any(axis=0), nonzero.argmax(axis=0), -1)
    out = np.zeros(len(goals), dtype=np.int64)
    for j, g in enumerate(goals):
        if g.reach:
            out[j] = int(first[j] >= 0 and reward[first[j], j] > 0)
        else:
            out[j] = int(not (reward[:, j] < 0).any())
    return out


def single_literal_goals(layout: GoalLayout) -> list[Goal]:
    """Every one-literal goal of the goal space, in goal-vector slot order."""
    goals = []
    for p in layout.propositions:
        for t in layout.types:
            value = t in (GoalType.REACH_POS, GoalType.MAINTAIN_POS)
            if t in (GoalType.REACH_POS, GoalType.REACH_NEG):
                goals.append(Goal.of(reach={p: value}))
            else:
                goals.append(Goal.of(maintain={p: value}))
    return goals


class GoalTracker:
    """Statistics of every tracked goal; all updates are vectorised over sub-envs."""

    def __init__(
        self, layout: GoalLayout, *, count_mode: str = "onset", success_window: int = 20, evidence_memory: int = 0,
        precondition_window: int = 0, context_counts: bool = False,
    ) -> None:
        """evidence_memory: 0 keeps no pursuit evidence; otherwise each new outcome scales the older
        ones of its (goal, start pattern) record by 1 − 1/evidence_memory.
        precondition_window: k states before each onset recorded for preconditions (0: none).
        context_counts: keep the onset counts by start literal behind `novelty_at`."""
        if count_mode not in ("onset", "step"):
            raise ValueError(f"count_mode must be 'onset' or 'step', got {count_mode!r}")
        if evidence_memory < 0 or precondition_window < 0:
            raise ValueError("evidence_memory and precondition_window must be >= 0")
        self.layout = layout
        self.count_mode = count_mode
        self.success_window = success_window
        self.evidence_memory = evidence_memory
        self.precondition_window = precondition_window
        self.evidence: dict[tuple[Goal, int], tuple[float, float]] = {}
        """(pursued goal, start label code) -> forgetting (successes, attempts)."""
        self.pooled_evidence: dict[Goal, tuple[float, float]] = {}
        """Pursued goal -> forgetting (successes, attempts) over every start pattern."""
        self.onsets = np.zeros(0, dtype=np.int64)
        """Per tracked goal: onsets inside pursued segments that fed `before`."""
        self.before = np.zeros((0, 0), dtype=np.float64)
        """before[g, h]: summed over g's recorded onsets, the share of the k states before it in which h held."""
        self.context_counts = context_counts
        num_props = len(layout.propositions)
        self.by_start = np.zeros((0, 2 * num_props), dtype=np.int64)
        """by_start[g, 2p + v]: onsets of g inside pursued segments whose start state had p = v."""
        self.goals: list[Goal] = []
        self.recombined: list[bool] = []
        self._index: dict[Goal, int] = {}
        self._pos = np.zeros((0, num_props), dtype=np.float32)
        self._neg = np.zeros((0, num_props), dtype=np.float32)
        self._size = np.zeros(0, dtype=np.float32)
        self.counts = np.zeros(0, dtype=np.int64)
        self.reward_sum = np.zeros(0, dtype=np.float64)
        self.pursuits = np.zeros(0, dtype=np.int64)
        self.recent: list[list[int]] = []
        self.pattern_counts: dict[int, int] = {}
        self.steps_observed = 0
        self.literal_events = np.zeros((num_props, 2), dtype=np.int64)
        """[p, v]: transitions observed in which proposition p became v (1: true, 0: false); an
        episode's first state is no transition."""
        for g in single_literal_goals(layout):
            self.add(g, recombined=False)

    # ---- membership ------------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.goals)

    def __contains__(self, goal: Goal) -> bool:
        return goal in self._index

    def index(self, goal: Goal) -> int:
        return self._index[goal]

    def add(self, goal: Goal, *, recombined: bool = True) -> bool:
        """Start tracking `goal` (False if it already is). New goals start with N(g) = 0."""
        if goal in self._index:
            return False
        if not goal.fits(self.layout.space):
            raise ValueError(f"{goal} does not fit goal space {self.layout.space.value!r}")
        props = self.layout.propositions
        pos = np.zeros(len(props), dtype=np.float32)
        neg = np.zeros(len(props), dtype=np.float32)
        for p, v in condition(goal):
            (pos if v else neg)[props.index(p)] = 1.0
        self._index[goal] = len(self.goals)
        self.goals.append(goal)
        self.recombined.append(recombined)
        self._pos = np.vstack([self._pos, pos])
        self._neg = np.vstack([self._neg, neg])
        self._size = np.append(self._size, pos.sum())
        self.counts = np.append(self.counts, 0)
        self.reward_sum = np.append(self.reward_sum, 0.0)
        self.pursuits = np.append(self.pursuits, 0)
        self.recent.append([])
        self.onsets = np.append(self.onsets, 0)
        self.before = np.pad(self.before, ((0, 1), (0, 1)))
        self.by_start = np.pad(self.by_start, ((0, 1), (0, 0)))
        return True

    # ---- achievement -----------------------------------------------------------------------------

    def achieved(self, labels: np.ndarray) -> np.ndarray:
        """bool (..., G): each tracked goal's condition holds in each label (bool (..., P))."""
        lab = np.asarray(labels, dtype=np.float32)
        return (lab @ self._pos.T == self._size) & (lab @ self._neg.T == 0)

    def observe(self, labels: np.ndarray, previous: np.ndarray | None = None) -> None:
        """Count the labels (bool (N, P)) of N newly visited states.

        previous: the labels of the states they were reached from, (N, P), with rows of NaN-free
        bools; pass None for first states of episodes (every goal that holds counts as an onset).
        """
        labels = np.asarray(labels, dtype=bool)
        now = self.achieved(labels)
        if previous is not None:
            before = np.asarray(previous, dtype=bool)
            changed = labels != before
            self.literal_events[:, 1] += (changed & labels).sum(axis=0)
            self.literal_events[:, 0] += (changed & ~labels).sum(axis=0)
            if self.count_mode == "onset":
                now = now & ~self.achieved(before)
        self.counts += now.sum(axis=0)
        for code in pattern_codes(labels).tolist():
            self.pattern_counts[code] = self.pattern_counts.get(code, 0) + 1
        self.steps_observed += len(labels)

    def label_visits(self, labels: np.ndarray) -> np.ndarray:
        """int64 (N,): how many observed states had each row's label (labels (N, P)), every
        proposition's value alike."""
        return np.array([self.pattern_counts.get(code, 0) for code in pattern_codes(np.asarray(labels, dtype=bool)).tolist()],
                        dtype=np.int64)  # fmt: skip

    def event_observed(self, literal: tuple[str, bool]) -> bool:
        """Some observed transition brought `literal` (p, v) about: p went from not v to v."""
        p, v = literal
        return bool(self.literal_events[self.layout.propositions.index(p), int(v)] > 0)

    def observed_labels(self) -> tuple[frozenset[str], ...]:
        """The label of every pattern a visited state has had (in code order): the world's possible
        labels as far as training has seen them."""
        codec = LabelCodec(self.layout.propositions)
        return tuple(codec.decode(code) for code in sorted(self.pattern_counts))

    def _patterns_satisfying(self, goal: Goal) -> dict[int, int]:
        """The visited label patterns (code: visits) whose label satisfies `goal`'s condition."""
        props = self.layout.propositions
        want_true = sum(1 << props.index(p) for p, v in condition(goal) if v)
        want_false = sum(1 << props.index(p) for p, v in condition(goal) if not v)
        return {code: n for code, n in self.pattern_counts.items() if (code & want_true) == want_true and not code & want_false}

    def likeliest_label(self, goal: Goal) -> frozenset[str] | None:
        """The label visited most often among those that satisfy `goal`'s condition: where a
        pursuit of `goal` most likely ends (ZoneEnv's reach(green): {green}, zones never
        overlapping). None if no visited state's label satisfied it."""
        matching = self._patterns_satisfying(goal)
        if not matching:
            return None
        return LabelCodec(self.layout.propositions).decode(max((n, code) for code, n in matching.items())[1])

    def condition_observed(self, goal: Goal) -> bool:
        """Some visited state's label satisfied `goal`'s condition (any conjunction, tracked or not)."""
        return bool(self._patterns_satisfying(goal))

    # ---- pursuit ---------------------------------------------------------------------------------

    def record_pursuit(self, pursued: Goal, labels: np.ndarray, extrinsic_return: float, start: np.ndarray | None = None) -> list[int]:
        """Credit a finished goal segment (labels bool (T, P) of the reached states) to every tracked
        sub-goal of `pursued`; returns the indices credited.

        start: the label (P,) of the state the segment started in; required when pursuit evidence is
        kept (its key), and the first state before an onset at the segment's first step."""
        labels = np.asarray(labels, dtype=bool)
        if len(labels) and self.evidence_memory:
            if start is None:
                raise ValueError("pursuit evidence is keyed by the segment's start label: pass start=")
            key = (pursued, int(pattern_codes(np.asarray(start, dtype=bool)[None])[0]))
            (won,) = segment_outcomes(labels, [pursued], self.layout)
            keep = 1.0 - 1.0 / self.evidence_memory
            succ, att = self.evidence.get(key, (0.0, 0.0))
            self.evidence[key] = (keep * succ + float(won), keep * att + 1.0)
            succ, att = self.pooled_evidence.get(pursued, (0.0, 0.0))
            self.pooled_evidence[pursued] = (keep * succ + float(won), keep * att + 1.0)
        if len(labels) and (self.precondition_window or self.context_counts):
            if self.context_counts and start is None:
                raise ValueError("onsets are counted by the segment's start label: pass start=")
            held = self.achieved(labels if start is None else np.vstack([np.asarray(start, dtype=bool)[None], labels]))
            if self.precondition_window:
                self._record_onsets(held)
            if self.context_counts:
                self.by_start[:, literal_slots(np.asarray(start, dtype=bool))] += segment_onsets(held).sum(axis=0)[:, None]
        credited = [k for k, h in enumerate(self.goals) if sub_goal(h, pursued)]
        if not credited or len(labels) == 0:
            return []
        outcomes = segment_outcomes(labels, [self.goals[k] for k in credited], self.layout)
        for k, success in zip(credited, outcomes.tolist(), strict=True):
            self.recent[k].append(success)
            del self.recent[k][: -self.success_window]
            self.pursuits[k] += 1
            self.reward_sum[k] += extrinsic_return
        return credited

    def _record_onsets(self, held: np.ndarray) -> None:
        """Onsets in a trajectory whose per-state achievement is `held` (bool (T, G)); its first
        state has no known past (so is no onset)."""
        k = self.precondition_window
        for t, onset in enumerate(segment_onsets(held), start=1):
            new = np.flatnonzero(onset)
            if len(new):
                self.onsets[new] += 1
                self.before[new] += held[max(0, t - k) : t].mean(axis=0)

    def evidence_of(self, goal: Goal, start_code: int) -> tuple[float, float]:
        """(successes, attempts) of pursuits of `goal` begun in label pattern `start_code` (0, 0 if none)."""
        return self.evidence.get((goal, start_code), (0.0, 0.0))

    def pooled_evidence_of(self, goal: Goal) -> tuple[float, float]:
        """(successes, attempts) of pursuits of `goal` from any start pattern (0, 0 if none)."""
        return self.pooled_evidence.get(goal, (0.0, 0.0))

    def precondition_lifts(self) -> np.ndarray:
        """(G, G): entry [g, h] is h's lift as a precondition of g: the mean share of the k states
        before g's recorded onsets in which h held, minus the share of all visited states in which h
        holds, clipped at 0 (0 for goals without recorded onsets). Zero on the diagonal and where h
        contradicts a literal of g: those hold before every onset of g trivially."""
        support = self.before / np.maximum(self.onsets, 1)[:, None]
        lift = np.clip(support - self.fraction_holding()[None, :], 0.0, None) * (self.onsets > 0)[:, None]
        contradicts = (self._pos @ self._neg.T + self._neg @ self._pos.T) > 0
        lift[contradicts] = 0.0
        np.fill_diagonal(lift, 0.0)
        return lift

    # ---- derived statistics ----------------------------------------------------------------------

    def novelty(self) -> np.ndarray:
        """novel(g) = 1 / N(g); 1 where N(g) = 0."""
        return 1.0 / np.maximum(self.counts, 1).astype(np.float64)

    def novelty_at(self, label: np.ndarray) -> np.ndarray:
        """novel(g) from a state labelled `label` (bool (P,)): 1 / N_here(g), where N_here(g) is the
        fewest onsets of g counted from segments begun where one of the state's literals held,
        among the literals from which g has been brought about at all. It is optimistic: g is
        novel here if any fact true here has rarely led to it (past a door that has just been
        opened, every goal behind it). A goal never brought about from any of the state's
        literals keeps its global novelty 1 / N(g), since no count says it can be from here.
        Requires `context_counts`."""
        if not self.context_counts:
            raise ValueError("novelty_at needs the counts by start literal: GoalTracker(context_counts=True)")
        counts = self.by_start[:, literal_slots(np.asarray(label, dtype=bool))]  # (G, P)
        fewest = np.where(counts > 0, counts, np.iinfo(np.int64).max).min(axis=1)
        return np.where(counts.any(axis=1), 1.0 / fewest, self.novelty())

    def utility_at(self, label: np.ndarray) -> np.ndarray:
        """u(g) = R(g) + novel(g) with novel(g) from a state labelled `label` (`novelty_at`)."""
        return self.mean_reward() + self.novelty_at(label)

    def mean_reward(self) -> np.ndarray:
        """R(g): mean extrinsic return of the segments pursuing g (0 if never pursued)."""
        return np.where(self.pursuits > 0, self.reward_sum / np.maximum(self.pursuits, 1), 0.0)

    def utility(self) -> np.ndarray:
        """u(g) = R(g) + novel(g) (§3.2)."""
        return self.mean_reward() + self.novelty()

    def success_rate(self) -> np.ndarray:
        """Recent pursuit success rate (NaN if never pursued)."""
        return np.array([np.mean(r) if r else np.nan for r in self.recent], dtype=np.float64)

    def attempts(self) -> np.ndarray:
        """Pursuits in the recent window."""
        return np.array([len(r) for r in self.recent], dtype=np.int64)

    def fraction_holding(self) -> np.ndarray:
        """Share of visited states whose label satisfies each goal (from the label-pattern counts)."""
        if not self.pattern_counts:
            return np.zeros(len(self.goals))
        codes = np.array(list(self.pattern_counts), dtype=np.int64)
        weights = np.array(list(self.pattern_counts.values()), dtype=np.float64)
        bits = ((codes[:, None] >> np.arange(len(self.layout.propositions))) & 1).astype(bool)
        return (self.achieved(bits) * weights[:, None]).sum(axis=0) / weights.sum()

    # ---- checkpointing ---------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        return {
            "goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g in self.goals],
            "recombined": list(self.recombined),
            "counts": self.counts.tolist(),
            "reward_sum": self.reward_sum.tolist(),
            "pursuits": self.pursuits.tolist(),
            "recent": [list(r) for r in self.recent],
            "pattern_codes": list(self.pattern_counts),
            "pattern_values": list(self.pattern_counts.values()),
            "steps_observed": self.steps_observed,
            "evidence_goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g, _ in self.evidence],
            "evidence_codes": [c for _, c in self.evidence],
            "evidence_values": [list(v) for v in self.evidence.values()],
            "pooled_goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g in self.pooled_evidence],
            "pooled_values": [list(v) for v in self.pooled_evidence.values()],
            "onsets": self.onsets.tolist(),
            "before": self.before.tolist(),
            "literal_events": self.literal_events.tolist(),
            "by_start": self.by_start.tolist(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        goals = [Goal.of(reach=[tuple(x) for x in r], maintain=[tuple(x) for x in m]) for r, m in state["goals"]]
        for g, rec in zip(goals, state["recombined"], strict=True):
            self.add(g, recombined=bool(rec))
        order = [self._index[g] for g in goals]
        if order != list(range(len(goals))):
            raise ValueError("tracked goals in the checkpoint do not start with this goal space's single literals")
        self.counts = np.array(state["counts"], dtype=np.int64)
        self.reward_sum = np.array(state["reward_sum"], dtype=np.float64)
        self.pursuits = np.array(state["pursuits"], dtype=np.int64)
        self.recent = [list(map(int, r)) for r in state["recent"]]
        self.pattern_counts = {int(c): int(v) for c, v in zip(state["pattern_codes"], state["pattern_values"], strict=True)}
        self.steps_observed = int(state["steps_observed"])
        goals = [Goal.of(reach=[tuple(x) for x in r], maintain=[tuple(x) for x in m]) for r, m in state["evidence_goals"]]
        self.evidence = {
            (g, int(c)): (float(v[0]), float(v[1]))
            for g, c, v in zip(goals, state["evidence_codes"], state["evidence_values"], strict=True)
        }
        if "pooled_goals" in state:
            pooled = [Goal.of(reach=[tuple(x) for x in r], maintain=[tuple(x) for x in m]) for r, m in state["pooled_goals"]]
            self.pooled_evidence = {g: (float(v[0]), float(v[1])) for g, v in zip(pooled, state["pooled_values"], strict=True)}
        else:  # a checkpoint from before the pooled record: the per-pattern records summed
            self.pooled_evidence = {}
            for (goal, _), (succ, att) in self.evidence.items():
                s0, a0 = self.pooled_evidence.get(goal, (0.0, 0.0))
                self.pooled_evidence[goal] = (s0 + succ, a0 + att)
        self.onsets = np.array(state["onsets"], dtype=np.int64)
        self.before = np.array(state["before"], dtype=np.float64).reshape(len(self.goals), len(self.goals))
        if "literal_events" in state:
            self.literal_events = np.array(state["literal_events"], dtype=np.int64).reshape(self.literal_events.shape)
        else:  # a checkpoint from before the record: count every event as seen, so that nothing is ruled out
            self.literal_events = np.ones_like(self.literal_events)
        if "by_start" in state:
            self.by_start = np.array(state["by_start"], dtype=np.int64).reshape(len(self.goals), -1)


def goal_text(goal: Goal) -> str:
    """The goal's condition as a propositional formula in Spot syntax (for filling templates);
    propositions Spot would read as operators (ZoneEnv's W, R) are quoted."""
    parts = [to_spot(ap(p)) if v else "!" + to_spot(ap(p)) for p, v in condition(goal)]
    return " & ".join(parts) if parts else "true"
