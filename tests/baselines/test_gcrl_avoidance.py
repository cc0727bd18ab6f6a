"""GCRL-LTL's run-time rule on crafted critic values: threat detection, action blending, value-based plans."""

from __future__ import annotations

import numpy as np

from ltlx.baselines.gcrl.avoidance import blend, candidate_actions, threat
from ltlx.baselines.gcrl.config import GCRLConfig
from ltlx.baselines.gcrl.policy import GCRLTaskPolicy, avoid_set, pursued_proposition, reach_layout
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalSpace

LOW, HIGH = np.array([-1.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32)


def test_threat_needs_both_the_threshold_and_the_goals_own_value():
    assert threat(0.5, {}) is None
    assert threat(0.5, {"a": 0.80}) is None  # below 0.85
    assert threat(0.5, {"a": 0.90}) == "a"
    assert threat(0.95, {"a": 0.90}) is None  # the goal is closer than the danger
    assert threat(0.5, {"a": 0.86, "b": 0.97}) == "b"  # the most dangerous one
    assert threat(0.97, {"a": 0.86, "b": 0.97}) is None  # equal is not above
    assert threat(0.1, {"a": 0.9}, threshold=0.95) is None


def test_candidates_are_the_nonzero_points_of_the_grid():
    c = candidate_actions(2)
    assert c.shape == (8, 2) and not (c == 0).all(1).any() and len({tuple(r) for r in c}) == 8


def test_blend_adds_the_safe_and_the_masked_goal_action():
    c = candidate_actions(2)
    q_threat = np.zeros(8)
    q_threat[[k for k, r in enumerate(c) if tuple(r) == (1.0, 0.0)][0]] = 0.9  # moving +x reaches z*
    q_threat[[k for k, r in enumerate(c) if tuple(r) == (-1.0, -1.0)][0]] = -0.5  # safest: away, down-left
    q_goal = np.zeros(8)
    q_goal[[k for k, r in enumerate(c) if tuple(r) == (1.0, 0.0)][0]] = 1.0  # best for g, but masked
    q_goal[[k for k, r in enumerate(c) if tuple(r) == (0.0, 1.0)][0]] = 0.8  # second best for g: +y
    np.testing.assert_array_equal(blend(q_goal, q_threat, c, LOW, HIGH), [-1.0, 0.0])  # (-1,-1) + (0,1)
    np.testing.assert_array_equal(blend(q_goal, q_threat, c, LOW, HIGH, weights=(0.5, 1.0)), [-0.5, 0.5])


def test_goal_shapes_a_reach_only_policy_can_pursue():
    assert pursued_proposition(Goal.of(reach={"b": True}, maintain={"a": False})) == "b"
    assert avoid_set(Goal.of(reach={"b": True}, maintain={"a": False, "c": False})) == ("a", "c")
    assert pursued_proposition(Goal.of(reach={"b": True, "a": True})) is None
    assert pursued_proposition(Goal.of(reach={"b": False})) is None
    assert pursued_proposition(Goal.of(reach={"W": True, "R": False}, maintain={"J": False})) == "W"  # GCRL's cube simplification
    assert pursued_proposition(Goal.of(reach={"b": True}, maintain={"a": True})) is None


class CraftedCritic:
    """V(s, p) from a table; candidate Q makes +x good for `goal_prop` and for `danger_prop`."""

    def __init__(self, values: dict[str, float]) -> None:
        self.layout = reach_layout(("a", "b", "c"))
        self.candidates = candidate_actions(2)
        self.table = values
        self.calls: list[tuple[str, ...]] = []

    def values(self, obs, props):
        self.calls.append(tuple(props))
        return np.array([self.table[p] for p in props], dtype=np.float32)

    def candidate_q(self, obs_row, prop):
        q = self.candidates[:, 0].copy()  # +x is best for every proposition
        return q if prop != "a" else q + 0.1 * self.candidates[:, 1]  # for the danger, +x+y is best

    def greedy(self, obs, props):
        return np.tile([0.3, 0.0], (len(props), 1)).astype(np.float32)


def _policy(values: dict[str, float]) -> tuple[GCRLTaskPolicy, CraftedCritic]:
    critic = CraftedCritic(values)
    policy = GCRLTaskPolicy(critic, GCRLConfig(), action_low=LOW, action_high=HIGH, env_step=0, seed=0, run="test")  # type: ignore[arg-type]
    return policy, critic


def test_policy_steers_away_only_when_the_forbidden_value_dominates():
    task = compile_formula("!a U b", GoalSpace.FULL)
    obs = np.zeros((1, 4), np.float32)
    none = np.zeros((1, 3), bool)
    policy, _ = _policy({"a": 0.5, "b": 0.6, "c": 0.1})
    policy.reset(0, task, obs[0], none[0])
    np.testing.assert_allclose(policy.act(obs, none), [[0.3, 0.0]])  # no danger: greedy toward b
    policy, _ = _policy({"a": 0.9, "b": 0.6, "c": 0.1})
    policy.reset(0, task, obs[0], none[0])
    steered = policy.act(obs, none)
    # safe = argmin Q(·, a) = (-1, -1); masked = argmax Q(·, a) = (1, 1); goal = first best other for b = (1, -1);
    # (-1, -1) + (1, -1) = (0, -2), clipped to the box
    np.testing.assert_allclose(steered, [[0.0, -1.0]])
    policy, _ = _policy({"a": 0.9, "b": 0.95, "c": 0.1})
    policy.reset(0, task, obs[0], none[0])
    np.testing.assert_allclose(policy.act(obs, none), [[0.3, 0.0]])  # b is closer than a: keep going


def test_plan_follows_value_based_costs_and_ends_on_acceptance():
    task = compile_formula("F a | F b", GoalSpace.FULL)
    obs = np.zeros((1, 4), np.float32)
    none = np.zeros((1, 3), bool)
    policy, _ = _policy({"a": 0.2, "b": 0.7, "c": 0.1})
    policy.reset(0, task, obs[0], none[0])
    assert pursued_proposition(policy.steps[0].goal) == "b"  # −log 0.7 < −log 0.2
    policy, _ = _policy({"a": 0.9, "b": 0.7, "c": 0.1})
    policy.reset(0, task, obs[0], none[0])
    assert pursued_proposition(policy.steps[0].goal) == "a"
    policy.act(obs, none)
    reached = np.array([[True, False, False]])
    np.testing.assert_array_equal(policy.act(obs, reached), [[0.0, 0.0]])  # accepted: nothing left to do
    assert policy.steps[0].done
