"""GCRL-LTL's run-time avoidance rule (spec baselines.md §2.5) and its continuous-action adaptation.

The rule, exactly as GCRL-LTL's `reaching.py`: query the single goal-conditioned critic once per
forbidden proposition z (V(s, z), z's goal in place of the current goal g). Danger means some
V(s, z) > 0.85; the most dangerous z* is acted on only if also V(s, z*) > V(s, g). Otherwise the
agent acts greedily toward g. (`threat`)

**Continuous-action adaptation (deviation).** GCRL-LTL's ZoneEnv policy picks one of 4 motion
primitives; on danger it adds the continuous outputs of a *safe* primitive (argmin of
π(·|s, z*)) and of the best *goal* primitive once the primitive the greedy policy would pick for
z* is masked out, weights [1, 1]. ltlx's policies act in the env's continuous box directly, so the
primitives become a fixed set of candidate actions (the 3^d − 1 non-zero points of {-1, 0, 1}^d:
8 directions for 2-d actions), ranked by the critic instead of by π:

- safe action = argmin_k Q(s, c_k, z*) — the candidate least valuable for reaching z*;
- masked action = argmax_k Q(s, c_k, z*) — what the greedy policy would do for z*;
- goal action = argmax_{k ≠ masked} Q(s, c_k, g);
- executed action = clip(w_safe · c_safe + w_goal · c_goal) to the action box, weights [1, 1].
(`blend`)
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

import numpy as np

from ltlx.baselines.gcrl.config import VALUE_THRESHOLD


def threat(goal_value: float, avoid_values: Mapping[str, float], threshold: float = VALUE_THRESHOLD) -> str | None:
    """The forbidden proposition to steer away from, or None to act greedily toward the goal.

    None when no V(s, z) exceeds `threshold`; else z* = argmax V(s, z) (ties: first in sorted
    order), returned only if V(s, z*) > V(s, g).
    """
    if not avoid_values:
        return None
    z_star = max(sorted(avoid_values), key=lambda z: avoid_values[z])
    worst = avoid_values[z_star]
    if worst > threshold and worst > goal_value:
        return z_star
    return None


def candidate_actions(action_dim: int) -> np.ndarray:
    """The 3^d − 1 non-zero points of {-1, 0, 1}^d, float32 (K, d) — the continuous stand-ins for primitives."""
    points = [p for p in itertools.product((-1.0, 0.0, 1.0), repeat=action_dim) if any(p)]
    return np.array(points, dtype=np.float32)


def blend(
    q_goal: np.ndarray,
    q_threat: np.ndarray,
    candidates: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    weights: tuple[float, float] = (1.0, 1.0),
) -> np.ndarray:
    """The action executed under danger (module docstring): q_goal, q_threat are Q(s, c_k, ·) over the K candidates."""
    safe = int(np.argmin(q_threat))
    masked = int(np.argmax(q_threat))
    goal_scores = np.where(np.arange(len(candidates)) == masked, -np.inf, q_goal)
    goal = int(np.argmax(goal_scores))
    action = weights[0] * candidates[safe] + weights[1] * candidates[goal]
    return np.clip(action, low, high).astype(np.float32)
