"""The explorer's task policy in its two pursuit styles: when each sets the goal vector it acts on."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.baselines.protogoal.policy import ProtoGoalTaskPolicy
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.explorer.plausibility import GvfSummary
from ltlx.explorer.policy import LtlxTaskPolicy, PursuitTaskPolicy, SubEnvPursuit
from ltlx.explorer.pursuit import Event
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalSpace
from tests.explorer.toy_explorer import LAYOUT, PROPS, label, toy_explorer

pytestmark = pytest.mark.spot
FORMULA = "F (b & !c)"  # node 0 --reach(b & !c)--> accepting


def _policy(kind: type[PursuitTaskPolicy]) -> PursuitTaskPolicy:
    """`kind` on an explorer that has seen b reached from the empty label, so the edge is plausible."""
    ex, _ = toy_explorer(ExplorerConfig(), np.stack([label(), label("b"), label("c"), label()]))
    ex.refresh(0)
    return kind(ex, edge_step_budget=1)


def _strengthened(policy: PursuitTaskPolicy, *true: str) -> np.ndarray:
    goal = policy.explorer.policy_goal(Goal.of(reach={"b": True, "c": False}), frozenset(true))
    assert goal is not None
    return policy.layout.encode(goal)


@pytest.mark.parametrize(("kind", "method"), [(LtlxTaskPolicy, "ltlx"), (ProtoGoalTaskPolicy, "protogoal")])
def test_a_timed_out_edge_picked_again_keeps_or_restrengthens_the_goal(kind: type[PursuitTaskPolicy], method: str) -> None:
    policy = _policy(kind)
    assert policy.method == method
    compiled = compile_formula(FORMULA, GoalSpace.FULL, propositions=PROPS)
    obs = np.zeros((1, *policy.agent.obs_shape), dtype=np.float32)  # type: ignore[attr-defined]
    policy.reset(0, compiled, obs[0], label())
    env = policy.envs[0]
    assert isinstance(env, SubEnvPursuit) and policy.last[0].event is Event.STARTED
    at_reset = _strengthened(policy)  # !c holds at the start: reach(b), maintain(!c)
    np.testing.assert_array_equal(env.goal_vec, at_reset)
    policy.act(obs, label()[None])  # the reset state was read already
    assert env.tick == 0
    policy.act(obs, label("c")[None])  # budget 1: timed out, and (after the one retry) the same edge goal again
    step = policy.last[0]
    assert step.event is Event.TIMEOUT and step.edge == (0, 1) and env.tick == 1
    if method == "ltlx":  # same (edge, goal): the goal vector stays as picked
        np.testing.assert_array_equal(env.goal_vec, at_reset)
    else:  # every fresh pick is strengthened where it is made: c holds now, so reach(b & !c)
        np.testing.assert_array_equal(env.goal_vec, _strengthened(policy, "c"))
        assert not np.array_equal(env.goal_vec, at_reset)
    # the task has ended; a new episode that is accepted at once acts on with the goal it had
    kept = env.goal_vec.copy()
    policy.act(obs, label("c")[None])
    assert policy.last[0].event is Event.NO_PLAN and policy.current_goal(0) is None
    policy.reset(0, compiled, obs[0], label("b"))
    assert policy.last[0].event is Event.ACCEPTED
    np.testing.assert_array_equal(policy.envs[0].goal_vec, kept)
    assert policy.act(obs, label("b")[None]).shape == (1,)


def _with(policy: PursuitTaskPolicy, **rules: object) -> PursuitTaskPolicy:
    import dataclasses

    torch.manual_seed(0)  # the same network for every policy of the test
    policy.explorer.agent.load_state_dict(_policy_agent_state())
    policy.explorer.config = dataclasses.replace(policy.explorer.config, **rules)
    return policy


def _actions(policy: PursuitTaskPolicy, obs: np.ndarray, steps: int) -> np.ndarray:
    compiled = compile_formula(FORMULA, GoalSpace.FULL, propositions=PROPS)
    for i in range(len(obs)):
        policy.reset(i, compiled, obs[i], label())
    labels = np.stack([label()] * len(obs))
    return np.stack([policy.act(obs, labels) for _ in range(steps)])


def _policy_agent_state() -> dict:
    torch.manual_seed(0)
    return _policy(LtlxTaskPolicy).agent.state_dict()


def test_evaluation_epsilon_replaces_that_share_of_greedy_actions_reproducibly() -> None:
    obs = np.random.default_rng(0).random((2, *_policy(LtlxTaskPolicy).agent.obs_shape)).astype(np.float32)  # type: ignore[attr-defined]
    greedy = _actions(_with(_policy(LtlxTaskPolicy)), obs, 400)
    assert (greedy == greedy[0]).all()  # a fixed state: the greedy action never changes
    noisy = _actions(_with(_policy(LtlxTaskPolicy), eval_epsilon=0.5), obs, 400)
    changed = (noisy != greedy).mean()
    assert 0.3 < changed < 0.45  # 0.5 random, of which 3 in 4 differ from the greedy action
    again = _actions(_with(_policy(LtlxTaskPolicy), eval_epsilon=0.5), obs, 400)
    np.testing.assert_array_equal(noisy, again)
    # A sub-env's draws are its own episode's: they do not depend on the other sub-envs.
    alone = _actions(_with(_policy(LtlxTaskPolicy), eval_epsilon=0.5), obs[:1], 400)
    np.testing.assert_array_equal(alone[:, 0], noisy[:, 0])
    reseeded = _with(_policy(LtlxTaskPolicy), eval_epsilon=0.5)
    reseeded.seed_eval(7)
    assert (_actions(reseeded, obs, 400) != noisy).any()


def _patrol_policy(forced_edges: bool) -> LtlxTaskPolicy:
    """ltlx's task policy on an explorer that has seen each proposition alone, never two at once."""
    rows = np.stack([label(), label("a"), label(), label("b"), label(), label("c"), label()])
    ex, _ = toy_explorer(ExplorerConfig(forced_edges=forced_edges), rows)
    ex.refresh(0)
    assert ex.tracker.observed_labels() == (frozenset(), frozenset("a"), frozenset("b"), frozenset("c"))
    return LtlxTaskPolicy(ex, edge_step_budget=10)


@pytest.mark.parametrize("forced_edges", [True, False])
def test_a_three_zone_patrol_plans_its_cycle_through_the_edges_the_automaton_takes_itself(forced_edges: bool) -> None:
    # Spot enters the accepting node of GF a & GF b & GF c on the last letter; Table 1 writes its
    # self-loop (a & b & c) into every exit's goal, a condition never observed. The exit the
    # entry label picks needs no move, and only forced edges let the planner see that.
    policy = _patrol_policy(forced_edges)
    compiled = compile_formula("GF a & GF b & GF c", GoalSpace.FULL, propositions=PROPS, infinite=True)
    obs = np.zeros((1, *policy.agent.obs_shape), dtype=np.float32)  # type: ignore[attr-defined]
    policy.reset(0, compiled, obs[0], label())
    plan = policy.envs[0].pursuit.plan
    if not forced_edges:
        assert plan is None or not plan.cycle
        return
    assert plan is not None and plan.loop is not None
    reached = sorted(p for step in plan.cycle for p, v in step.goal.reach if v)
    assert reached == ["a", "b", "c"]
    accepting = compiled.task_graph.accepting_nodes
    exits = [step for step in plan.cycle if step.src in accepting]
    assert exits and all(step.weight == 0.0 for step in exits)


@pytest.mark.parametrize(("overrides", "proven"), [({}, 0.7), ({"tau_mastered": 0.6}, 0.6), ({"tau_proven": 0.5}, 0.5)])
def test_the_explorer_judges_proven_goals_at_tau_proven_else_tau_mastered(overrides: dict[str, float], proven: float) -> None:
    agent = make_dqn((4,), LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    ex = Explorer(config=ExplorerConfig(**overrides), layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(num_actions=4))
    assert ex.rules.tau_proven == proven


def test_evaluation_rules_re_judge_with_a_new_proof_threshold() -> None:
    from ltlx.explorer.policy import apply_evaluation_rules

    agent = make_dqn((4,), LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    ex = Explorer(config=ExplorerConfig(), layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(num_actions=4))
    before = ex.evaluator.version
    apply_evaluation_rules(ex, {"explorer.mastered_controllable": True, "tau_proven": 0.4})
    assert ex.planning_rules.mastered_controllable and ex.planning_rules.tau_proven == 0.4 and ex.config.tau_proven == 0.4
    assert ex.config.eval_mastered_controllable is True and not ex.rules.mastered_controllable  # plans only
    assert ex.evaluator.version > before  # the verdicts were made anew
    apply_evaluation_rules(ex, {"tau_proven": None})
    assert ex.planning_rules.tau_proven == ex.rules.tau_proven == ex.config.tau_mastered


def _proven_but_low_gap(**config: object) -> Explorer:
    """An explorer whose reach(b) succeeded in all ten pursuits while its GVF gap (0.01) is under τ2."""
    agent = make_dqn((4,), LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    ex = Explorer(config=ExplorerConfig(**config), layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(num_actions=4))
    rows = np.stack([label(), label("b"), *[label()] * 6])  # b rare: not satisfied without control
    ex.observe(np.zeros((7, 4), dtype=np.float32), rows[1:], rows[:-1], np.random.default_rng(0))
    reach_b = Goal.of(reach={"b": True})
    for _ in range(10):
        ex.tracker.record_pursuit(reach_b, np.stack([label(), label("b")]), 1.0)
    goals = tuple(ex.tracker.goals)
    ex.summary = GvfSummary(step=1, reach_value=dict.fromkeys(goals, 0.9), seek_mean=dict.fromkeys(goals, 0.5), forced_mean=dict.fromkeys(goals, 0.49))
    ex.refresh(1)
    return ex


def test_plans_judge_by_the_evaluation_rule_while_training_keeps_the_papers() -> None:
    reach_b = Goal.of(reach={"b": True})
    same = _proven_but_low_gap()
    assert same.planning_evaluator() is same.evaluator and same.verdicts[reach_b].controllable is False
    ex = _proven_but_low_gap(eval_mastered_controllable=True)
    planning = ex.planning_evaluator()
    assert planning is not ex.evaluator and planning is ex.planning_evaluator()  # one per refresh
    assert ex.verdicts[reach_b].controllable is False  # training: the gap decides
    assert planning.verdicts[reach_b].controllable is True  # plans: ten successes prove it
    compiled = compile_formula("F b", GoalSpace.FULL, propositions=PROPS)
    assert ex.evaluator.annotate(compiled).plan is None and planning.annotate(compiled).plan is not None
    ex.refresh(2)
    assert ex.planning_evaluator() is not planning  # the statistics may have moved: judged anew


@pytest.mark.parametrize("stay_goal", ["maintain", "reach"])
def test_a_stay_hands_the_policy_its_maintain_goal_or_its_reach_form_unstrengthened(stay_goal: str) -> None:
    import dataclasses

    policy = _patrol_policy(forced_edges=True)
    policy.explorer.config = dataclasses.replace(policy.explorer.config, stay_goal=stay_goal)
    compiled = compile_formula("FG a & G !b", GoalSpace.FULL, propositions=PROPS, infinite=True)
    obs = np.zeros((1, *policy.agent.obs_shape), dtype=np.float32)  # type: ignore[attr-defined]
    policy.reset(0, compiled, obs[0], label())
    assert not policy.last[0].stay
    policy.act(obs, label()[None])  # the reset state was read already
    policy.act(obs, label("a")[None])  # in a: the plan jumps into the accepting part and stays
    step = policy.last[0]
    assert step.stay and step.node in compiled.task_graph.accepting_nodes
    expected = Goal.of(maintain={"a": True, "b": False}) if stay_goal == "maintain" else Goal.of(reach={"a": True}, maintain={"b": False})
    np.testing.assert_array_equal(policy.envs[0].goal_vec, LAYOUT.encode(expected))


@pytest.mark.parametrize("on", [False, True])
def test_hold_edges_are_kept_and_deviations_excluded_in_training_and_evaluation_alike(on: bool) -> None:
    config = ExplorerConfig(edge_observed="reach" if on else "condition", exclude_deviations=on)
    rows = np.stack([label(), label("a"), label(), label("b"), label()])  # a and b, never at once
    ex, shape = toy_explorer(config, rows, templates=("hold-2",))
    ex.refresh(0)
    compiled = compile_formula("F(a & (a U b))", GoalSpace.FULL, propositions=PROPS)
    carry = Goal.of(reach={"b": True}, maintain={"a": True})
    kept = {(i.src, i.dst, i.goal) for i in ex.evaluator.annotate(compiled).goals if i.goal == carry and math.isfinite(i.weight)}
    assert bool(kept) is on  # the edge towards b while keeping a: pruned unless judged literal by literal
    policy = LtlxTaskPolicy(ex, edge_step_budget=10)
    policy.reset(0, compiled, np.zeros(shape, dtype=np.float32), label())
    assert policy.envs[0].pursuit.exclude_deviations is on
    task = ex._begin(ex.sampler.fallback(label(), np.random.default_rng(0), step=0, hyp_id=0), 0, np.zeros(shape), frozenset(), 0, weighted=False)
    assert task is not None and task.pursuit.exclude_deviations is on
