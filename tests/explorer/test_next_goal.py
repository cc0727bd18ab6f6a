"""The goal after the current one, for a learner that reads it (`agent.sac.next_goal_share`): the
plan's next step, the goal the policy will be handed there, and the evaluation acting on both."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.sac import make_sac
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.explorer.policy import LtlxTaskPolicy, apply_evaluation_rules
from ltlx.explorer.pursuit import Pursuit
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace
from ltlx.taskgraph.model import TaskEdge

pytestmark = pytest.mark.spot
PROPS = ("a", "b", "c")
LAYOUT = GoalLayout(PROPS, GoalSpace.FULL)
OBS_DIM = 6


def one_zone(edge: TaskEdge, goal: Goal) -> float:
    """At most one proposition holds at a time (ZoneEnv): goals that need two are out."""
    return math.inf if sum(v for _, v in goal.reach + goal.maintain) > 1 else 1.0


def _explorer(share: float, next_goal: bool = True) -> Explorer:
    torch.manual_seed(0)
    agent = make_sac(OBS_DIM, LAYOUT.dim, 2, SACConfig(hidden=(16,), next_goal_share=share))
    explorer = Explorer(config=ExplorerConfig(next_goal=next_goal), layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(box_dim=2))
    # a then b seen reached, so plausibility keeps the edges of F(a & F(!a & b))
    rows = np.array([[p in true for p in PROPS] for true in ((), ("a",), ("b",), ())])
    explorer.observe(np.zeros((3, OBS_DIM), dtype=np.float32), rows[1:], rows[:-1], np.random.default_rng(0))
    explorer.refresh(0)
    return explorer


def test_the_upcoming_step_is_the_next_one_and_none_after_a_paths_last() -> None:
    pursuit = Pursuit(compile_formula("F(a & F(!a & b))", GoalSpace.FULL, propositions=PROPS))
    pursuit.reset(frozenset())
    first, second = pursuit.plan.steps
    assert pursuit.upcoming({"a"}) == second
    pursuit.step({"a"})
    assert pursuit.current[1] == second.goal and pursuit.upcoming({"b"}) is None
    sequence = Pursuit(compile_formula("F(a & F b)", GoalSpace.FULL, propositions=PROPS))
    sequence.reset(frozenset(), one_zone)
    assert len(sequence.plan.steps) == 2 and sequence.upcoming({"a"}) == sequence.plan.steps[1]
    assert sequence.upcoming({"a", "b"}) is None  # a & b: the automaton goes on to the goal by itself


def test_a_lasso_goes_round_and_an_accepting_node_left_at_once_is_planned_from_where_it_goes() -> None:
    compiled = compile_formula("GF a & GF b", GoalSpace.FULL, propositions=PROPS, infinite=True)
    pursuit = Pursuit(compiled)
    pursuit.reset(frozenset(), one_zone)
    plan = pursuit.plan
    assert plan.loop is not None and len(plan.cycle) == 2 and plan.loop + 2 == len(plan.steps)
    leave, into_b = plan.cycle  # out of the accepting node, then reach(b) back into it
    assert into_b.goal == Goal.of(reach={"b": True}) and compiled.automaton.step(into_b.dst, {"a", "b"}) == into_b.dst
    pursuit.position = plan.loop
    assert pursuit.upcoming({"a"}, one_zone) == into_b
    pursuit.position = len(plan.steps) - 1
    assert pursuit.upcoming({"a", "b"}, one_zone) == leave  # where a & b held, the cycle would go round as planned
    # In b alone the accepting node (self-loop a & b) is left at once by its !a exit: the plan's
    # own exit is never pursued, a plan made where the automaton goes is
    after = compiled.automaton.step(into_b.dst, {"b"})
    assert after != into_b.dst
    replanned = pursuit.upcoming({"b"}, one_zone)
    assert replanned is not None and replanned != leave
    assert replanned == pursuit.planner(compiled.task_graph, after, one_zone).steps[0] and replanned.src == after


def test_the_next_goal_is_strengthened_where_the_current_one_will_be_achieved() -> None:
    explorer = _explorer(0.5)
    pursuit = Pursuit(compile_formula("F(a & F(!a & b))", GoalSpace.FULL, propositions=PROPS))
    step = pursuit.reset(frozenset())
    goal = explorer.policy_goal(step.goal, frozenset())
    assert goal == Goal.of(reach={"a": True})
    # !a holds now, but not where reach(a) ends: the next goal keeps both reach literals
    assert explorer.next_policy_goal(pursuit, step, goal, frozenset()) == Goal.of(reach={"a": False, "b": True})
    assert explorer.policy_goal(pursuit.upcoming({"a"}).goal, frozenset()) == Goal.of(reach={"b": True}, maintain={"a": False})
    assert _explorer(0.0).next_policy_goal(pursuit, step, goal, frozenset()) is None
    withheld = _explorer(0.5)
    apply_evaluation_rules(withheld, {"explorer.next_goal": False})  # what `ltlx eval --set` applies
    assert withheld.next_policy_goal(pursuit, step, goal, frozenset()) is None


def _started_on_a_sequence(explorer: Explorer):  # noqa: ANN202
    """An evaluation policy started on F(a & F(!a & b)) with nothing true: the policy, its sub-env,
    the observation and the empty label."""
    policy = LtlxTaskPolicy(explorer, edge_step_budget=50)
    compiled = compile_formula("F(a & F(!a & b))", GoalSpace.FULL, propositions=PROPS)
    obs = np.random.default_rng(0).uniform(0, 1, (1, OBS_DIM)).astype(np.float32)
    none = np.zeros((1, len(PROPS)), dtype=bool)
    policy.reset(0, compiled, obs[0], none[0])
    return policy, policy.envs[0], obs, none


def test_the_evaluation_acts_on_the_goal_and_the_next_one() -> None:
    explorer = _explorer(0.5)
    policy, env, obs, none = _started_on_a_sequence(explorer)
    np.testing.assert_array_equal(env.goal_vec, LAYOUT.encode(Goal.of(reach={"a": True})))
    np.testing.assert_array_equal(env.next_vec, LAYOUT.encode(Goal.of(reach={"a": False, "b": True})))
    actions = policy.act(obs, none)
    agent = explorer.agent
    np.testing.assert_array_equal(actions, agent.act(obs, env.goal_vec[None], explore=False, step=0, next_goal=env.next_vec[None]))
    assert not np.array_equal(actions, agent.act(obs, env.goal_vec[None], explore=False, step=0))
    policy.act(obs, np.array([[True, False, False]]))  # a: on to the plan's last edge, nothing after it
    assert env.next_vec is None
    np.testing.assert_array_equal(policy.act(obs, none), agent.act(obs, env.goal_vec[None], explore=False, step=0))


def test_with_next_goal_off_a_learner_that_reads_one_acts_on_the_current_goal_alone() -> None:
    explorer = _explorer(0.5, next_goal=False)
    policy, env, obs, none = _started_on_a_sequence(explorer)
    assert len(env.pursuit.plan.steps) == 2 and env.next_vec is None  # two edges, yet none handed
    assert explorer.next_policy_goal(env.pursuit, env.last, env.last.goal, env.label, env.weigh) is None
    np.testing.assert_array_equal(policy.act(obs, none), explorer.agent.act(obs, env.goal_vec[None], explore=False, step=0))


def test_a_learner_that_reads_no_next_goal_is_never_handed_one() -> None:
    agent = make_dqn((OBS_DIM,), LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    # next goals switched on: the learner alone is what withholds them
    explorer = Explorer(config=ExplorerConfig(next_goal=True), layout=LAYOUT, templates=("sequence-1",), agent=agent, actions=ActionSpec(num_actions=4))
    policy = LtlxTaskPolicy(explorer, edge_step_budget=50)
    compiled = compile_formula("F(a & F(!a & b))", GoalSpace.FULL, propositions=PROPS)
    obs = np.zeros((1, OBS_DIM), dtype=np.float32)
    policy.reset(0, compiled, obs[0], np.zeros(len(PROPS), dtype=bool))
    assert policy.envs[0].next_vec is None
    assert policy.act(obs, np.zeros((1, len(PROPS)), dtype=bool)).shape == (1,)
