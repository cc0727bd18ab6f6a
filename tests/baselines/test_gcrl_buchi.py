"""GCRL-LTL's Büchi loops on ltlx's lasso planner: prefix + 5·loop from the initial value map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltlx.baselines.gcrl.config import OMEGA, GCRLConfig
from ltlx.baselines.gcrl.policy import GCRLTaskPolicy, stay_proposition
from ltlx.explorer.pursuit import Event
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal

from tests.baselines.test_gcrl_avoidance import HIGH, LOW, CraftedCritic

pytestmark = pytest.mark.spot
OBS = np.zeros((1, 4), np.float32)
VALUES = {"a": 0.5, "b": 0.9, "c": 0.8}


def _policy(formula: str, **config: float) -> GCRLTaskPolicy:
    policy = GCRLTaskPolicy(CraftedCritic(VALUES), GCRLConfig(**config), action_low=LOW, action_high=HIGH, env_step=0, seed=0, run="t")  # type: ignore[arg-type]
    policy.reset(0, compile_formula(formula, infinite=True), OBS[0], np.zeros(3, bool))
    return policy


def label(*props: str) -> np.ndarray:
    return np.array([[p in props for p in "abc"]])


def test_patrol_loop_costs_prefix_plus_omega_times_the_loop_from_the_initial_values() -> None:
    policy = _policy("GF b & GF c & G !a")
    plan = policy.pursuits[0].plan
    assert plan.loop is not None and plan.loop_weight == OMEGA == 5.0
    prefix, loop = sum(s.weight for s in plan.prefix), sum(s.weight for s in plan.cycle)
    assert loop == pytest.approx(-math.log(VALUES["b"]) - math.log(VALUES["c"]))  # the bypassed edge costs 0
    assert plan.cost == pytest.approx(prefix + 5.0 * loop)
    reached = {p for s in plan.cycle for p, v in s.goal.reach if v}
    assert reached == {"b", "c"} and all(("a", False) in s.goal.maintain for s in plan.cycle)
    assert _policy("GF b & GF c & G !a", omega=1.0).pursuits[0].plan.loop_weight == 1.0


def test_patrol_is_pursued_round_and_round() -> None:
    policy = _policy("GF b & GF c & G !a")
    policy.act(OBS, label())  # reset read this state's label
    visits = []
    for props in ["c", "c", "", "b", "b", "", "c", "b", "", "c", "b"]:
        policy.act(OBS, label(*props))
        visits.append(policy.pursuits[0].visits)
        assert not policy.steps[0].done
    assert visits[-1] == 3  # one per c-then-b


def test_stay_is_pursued_as_reach_of_the_kept_proposition() -> None:
    assert stay_proposition(Goal.of(maintain={"a": True, "b": False})) == "a"
    assert stay_proposition(Goal.of(maintain={"a": True, "c": True})) is None
    policy = _policy("FG a")
    assert policy.target(policy.steps[0].goal) == "a"
    policy.act(OBS, label())
    policy.act(OBS, label("a"))
    step = policy.steps[0]
    assert step.event is Event.EDGE_DONE and step.goal == Goal.of(maintain={"a": True}) and policy.target(step.goal) == "a"
    np.testing.assert_allclose(policy.act(OBS, label("a")), [[0.3, 0.0]])  # the reach(a) policy keeps the robot there
    assert policy.pursuits[0].visits == 2


def test_co_safe_tasks_still_plan_without_loops() -> None:
    policy = GCRLTaskPolicy(CraftedCritic(VALUES), GCRLConfig(), action_low=LOW, action_high=HIGH, env_step=0, seed=0, run="t")  # type: ignore[arg-type]
    policy.reset(0, compile_formula("F a | F b"), OBS[0], np.zeros(3, bool))
    assert policy.pursuits[0].plan.loop is None and policy.target(policy.steps[0].goal) == "b"
