"""Hindsight goals for reach/maintain goal spaces, built from what actually happened.

A transition i of a goal segment reached label l[i] (the label of s_{i+1}). Relabelling picks an
*achieved step* j of the same segment (a step whose label offers a reach literal of the goal
space) and builds a goal that the agent really did satisfy from s_i:

- one reach literal, drawn uniformly from the literals true in l[j] that the space allows
  (reach(p) for p ∈ l[j]; reach(!p) for p ∉ l[j] if the space has reach(!p)); with
  `changed_only`, only from those that were false at s_i, the literals the segment brought about
  (a literal that already holds at s_i is a one-step success under R, and with reach(!p) in the
  space most literals are such: every proposition that is simply false all along);
- with `literal_weights`, the draw is weighted instead of uniform (weighted sampling without
  replacement by exponential keys, u^(1/w)): `ReplayConfig.relabel_rarity` weighs each literal by
  how seldom the agent has brought it about, so the few segments that reach a rare goal teach that
  goal rather than the common literals they also pass;
- with `reach_literals` k > 1, a conjunction: a number m drawn uniformly from 1..min(k, number of
  candidates), and m distinct candidate literals (reach(a & b) when a and b both hold at step j).
  The task graph's edges ask for such conjunctions (Table 1: F(a & F b) has the edge a & b), and a
  learner that is only ever relabelled with one reach literal has no positive target for them;
- maintain literals drawn from those that held at the start state s_i (the default, so that a
  hindsight goal can also end in a violation, R = -1, when the literal broke before step j),
  or, with `hindsight_violations=False`, from those that held at every step i..j (the window
  the goal covers, so the hindsight goal is a success); each kept with probability
  `maintain_prob`, never on a reach proposition.

Worked example, propositions (a, b, c), space reach+maintain_neg, labels of one segment

    step:   0    1    2    3
    label:  {}   {}   {b}  {a}

For i = 0 and j = 3 the reach literal is a; over the window 0..3 proposition c stayed false
(b did not), so the window rule gives reach(a) ∧ maintain(!c) or just reach(a); the start-state
rule may also give reach(a) ∧ maintain(!b), which R scores -1 at step 2.

The reward of a relabelled transition is never computed here: the replay buffer evaluates the
injected R on the sampled goal, so hindsight rewards and real rewards come from one function.
"""

from __future__ import annotations

import numpy as np

from ltlx.taskgraph.goals import GoalLayout, GoalType


def achieved_mask(labels: np.ndarray, layout: GoalLayout) -> np.ndarray:
    """Which labels (bool, shape (T, P)) offer at least one reach literal of `layout.space`."""
    types = layout.types
    achieved = np.zeros(labels.shape[0], dtype=bool)
    if GoalType.REACH_POS in types:
        achieved |= labels.any(axis=-1)
    if GoalType.REACH_NEG in types:
        achieved |= (~labels).any(axis=-1)
    return achieved


def hindsight_goals(
    reach_labels: np.ndarray,
    true_counts: np.ndarray,
    window: np.ndarray,
    layout: GoalLayout,
    maintain_prob: float,
    rng: np.random.Generator,
    start_labels: np.ndarray | None = None,
    reach_literals: int = 1,
    literal_weights: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Build one hindsight goal per row.

    reach_labels: bool (B, P), the label l[j] of the chosen achieved step.
    true_counts:  int (B, P), how many labels of the maintain window had each proposition true.
    window:       int (B,), the number of labels in the maintain window; 0 means "no maintain literals".
    start_labels: bool (B, P), the label of s_i; if given, reach literals that already held there
                  are not candidates (`changed_only` above), so a row may get no goal.
    reach_literals: the most reach literals in one goal (1: a single reach literal).
    literal_weights: float (P, 2), positive weights of the reach literals (p, !p); None draws
                  uniformly (and consumes the generator exactly as the weighted draw does).
    Returns (goals, ok): multi-hot float32 (B, layout.dim), and whether row b got a goal (False
    where l[j] offers no reach literal of the space; that row's goal is all zeros).
    """
    batch, num_props = reach_labels.shape
    types = layout.types
    num_types = len(types)
    goals = np.zeros((batch, num_props, num_types), dtype=np.float32)

    # Reach: candidate literals as a (B, P, 2) mask over (p, !p); pick per row by taking the
    # largest keys restricted to the candidates: uniform noise u, or log(u) / w for weights w
    # (the same order as u^(1/w), which draws m literals without replacement with probability
    # proportional to w; for equal weights it is the order of u itself).
    reach_candidates = np.zeros((batch, num_props, 2), dtype=bool)
    if GoalType.REACH_POS in types:
        reach_candidates[:, :, 0] = reach_labels
    if GoalType.REACH_NEG in types:
        reach_candidates[:, :, 1] = ~reach_labels
    if start_labels is not None:
        start = np.asarray(start_labels, dtype=bool)
        reach_candidates &= np.stack([~start, start], axis=-1)
    keys = rng.random(reach_candidates.shape)
    if literal_weights is not None:
        weights = np.asarray(literal_weights, dtype=np.float64)
        if weights.shape != (num_props, 2) or not (weights > 0).all():
            raise ValueError(f"literal_weights must be positive with shape ({num_props}, 2), got {weights.shape}")
        # u is clipped above 0 so that every candidate's key stays above the non-candidates' -inf
        keys = np.log(np.maximum(keys, np.finfo(np.float64).tiny)) / weights[None]
    candidate = reach_candidates.reshape(batch, -1)
    noise = np.where(candidate, keys.reshape(batch, -1), -np.inf)
    ok = candidate.any(axis=1)
    if reach_literals == 1:
        chosen = np.zeros((batch, num_props * 2), dtype=bool)
        chosen[np.arange(batch), noise.argmax(axis=1)] = True
    else:
        # The m highest keys among the candidates: m distinct literals, drawn as the keys weigh them.
        available = candidate.sum(axis=1)
        size = 1 + np.floor(rng.random(batch) * np.minimum(reach_literals, np.maximum(available, 1))).astype(np.int64)
        order = np.argsort(-noise, axis=1, kind="stable").argsort(axis=1, kind="stable")
        chosen = (order < size[:, None]) & candidate
    chosen &= ok[:, None]
    chosen = chosen.reshape(batch, num_props, 2)
    for column, goal_type in ((0, GoalType.REACH_POS), (1, GoalType.REACH_NEG)):
        if goal_type in types:
            goals[:, :, types.index(goal_type)] = chosen[:, :, column]
    reach_props = chosen.any(axis=-1)

    # Maintain: literals constant over the whole window, excluding the reach propositions.
    has_window = (window > 0)[:, None]
    always_true = has_window & (true_counts == window[:, None])
    always_false = has_window & (true_counts == 0)
    not_reach_prop = ~reach_props
    keep = rng.random((batch, num_props)) < maintain_prob
    for mask, goal_type in ((always_true, GoalType.MAINTAIN_POS), (always_false, GoalType.MAINTAIN_NEG)):
        if goal_type in types:
            goals[:, :, types.index(goal_type)] = (mask & not_reach_prop & keep & ok[:, None]).astype(np.float32)

    return goals.reshape(batch, num_props * num_types), ok
