"""Proto-goal RL: the bandit's goal distribution, the greedy edge rule at evaluation, and learning on the toy grid."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import ltlx.envs.registry  # noqa: F401  (registers the toy ids)
from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.baselines.protogoal.bandit import ProtoGoalBandit, candidate_goals, goal_distribution
from ltlx.baselines.protogoal.policy import ProtoGoalTaskPolicy, greedy_choice, load_task_policy
from ltlx.config.registry import load_registry
from ltlx.config.run_dir import create_run_dir
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.loaders import load_run_policy
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.explorer.plausibility import Verdict
from ltlx.explorer.pursuit import Event
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace
from ltlx.train.explore import train_explorer

PROPS = ("a", "b", "c")
LAYOUT = GoalLayout(PROPS, GoalSpace.FULL)

TOY_STEPS = 20_000
"""Training budget of the learning test: about 30 s on 2 CPU cores (34 s measured)."""
TOY_SUCCESS = 0.4
"""Required toy-suite success of the greedy policy after TOY_STEPS (measured: 0.55 on 40 episodes,
seed 0; the untrained policy reaches 0.10 after 4k steps, 0.30 after 12k)."""


def _explorer(**overrides: object) -> Explorer:
    env = gym.make("ltlx/Toy-v0")
    shape = env.observation_space.shape
    env.close()
    assert shape is not None
    agent = make_dqn(shape, LAYOUT.dim, 4, DQNConfig(hidden=(16,)))
    return Explorer(
        config=ExplorerConfig(**overrides), layout=LAYOUT, templates=("sequence-1",), agent=agent,  # type: ignore[arg-type]
        actions=ActionSpec(num_actions=4), high_level=ProtoGoalBandit(),
    )  # fmt: skip


def _label(*true: str) -> np.ndarray:
    return np.array([p in true for p in PROPS])


def _verdict(goal: Goal, plausible: bool) -> Verdict:
    return Verdict(goal=goal, count=1, observed=True, reachable=plausible, controllable=True, passive=False, reach_value=0.5, gap=0.5)


def test_bandit_samples_plausible_reach_goals_in_proportion_to_utility() -> None:
    ex = _explorer()
    tr = ex.tracker
    ab = Goal.of(reach={"a": True, "b": False})  # recombined: reach(a & !b)
    tr.add(ab)
    reach = {p: tr.index(Goal.of(reach={p: True})) for p in PROPS}
    # N(g), pursuits and returns by hand: u = R + 1/N
    tr.counts[:] = 4
    tr.counts[reach["a"]], tr.counts[reach["b"]], tr.counts[reach["c"]], tr.counts[tr.index(ab)] = 1, 2, 5, 4
    tr.pursuits[reach["b"]], tr.reward_sum[reach["b"]] = 2, 1.0  # R(b) = 0.5
    ex.verdicts = {g: _verdict(g, plausible=g != Goal.of(reach={"c": True})) for g in tr.goals}  # reach(c) implausible
    names = frozenset[str]()
    cands = candidate_goals(ex, names)
    goals = [tr.goals[k] for k in cands]
    # plausible, with a reach literal, not already achieved here (reach(!p) holds in the empty label)
    assert set(goals) == {Goal.of(reach={"a": True}), Goal.of(reach={"b": True}), ab}
    utility = {Goal.of(reach={"a": True}): 1.0, Goal.of(reach={"b": True}): 0.5 + 0.5, ab: 0.25}
    expected = np.array([utility[g] for g in goals]) / sum(utility.values())
    np.testing.assert_allclose(goal_distribution(tr, cands), expected)

    rng = np.random.default_rng(0)
    draws = 20_000
    seen = Counter(ex.start_task(0, np.zeros(1), _label(), rng, step=0).hypothesis.goal for _ in range(draws))  # type: ignore[attr-defined]
    assert set(seen) == set(goals)
    freq = np.array([seen[g] / draws for g in goals])
    sigma = np.sqrt(expected * (1 - expected) / draws)
    assert np.all(np.abs(freq - expected) < 4 * sigma + 1e-3), (freq, expected)


def test_bandit_task_is_the_strengthened_goal_pursued_to_reward_or_timeout() -> None:
    ex = _explorer(edge_step_budget=3)
    tr = ex.tracker
    ab = Goal.of(reach={"a": True, "b": False})
    tr.add(ab)
    tr.counts[:] = 0
    tr.counts[tr.index(ab)] = 1  # the only observed candidate
    ex.verdicts = {}
    task = ex.start_task(0, np.zeros(1), _label(), np.random.default_rng(1), step=0)
    assert task.hypothesis.goal == ab and not task.hypothesis.fallback  # type: ignore[attr-defined]
    assert task.goal == Goal.of(reach={"a": True}, maintain={"b": False})  # !b holds: strengthened
    assert ex.advance(task, np.zeros(1), _label("c")).event is Event.CONTINUE
    assert ex.advance(task, np.zeros(1), _label("a")).event is Event.ACCEPTED and task.last.done
    task = ex.start_task(0, np.zeros(1), _label(), np.random.default_rng(1), step=0)
    assert ex.advance(task, np.zeros(1), _label("b")).event is Event.VIOLATED
    task = ex.start_task(0, np.zeros(1), _label(), np.random.default_rng(1), step=0)
    events = [ex.advance(task, np.zeros(1), _label()).event for _ in range(3)]
    assert events == [Event.CONTINUE, Event.CONTINUE, Event.TIMEOUT] and task.last.done
    # nothing observed: reach(p) for a proposition false now
    tr.counts[:] = 0
    task = ex.start_task(0, np.zeros(1), _label("a", "b"), np.random.default_rng(2), step=0)
    assert task.hypothesis.fallback and task.goal == Goal.of(reach={"c": True})  # type: ignore[attr-defined]


def test_greedy_choice_takes_the_highest_value_first_among_equals() -> None:
    g1, g2 = Goal.of(reach={"a": True}), Goal.of(reach={"b": True})
    assert greedy_choice([(0, 1, g1), (0, 2, g2)], np.array([0.2, 0.7])) == (0, 2, g2)
    assert greedy_choice([(0, 1, g1), (0, 2, g2)], np.array([0.5, 0.5])) == (0, 1, g1)
    assert greedy_choice([], np.array([])) is None


def test_eval_policy_pursues_the_highest_value_edge_and_repicks() -> None:
    ex = _explorer()
    policy = ProtoGoalTaskPolicy(ex, edge_step_budget=2, env_step=7, seed=3, run="r")
    assert (policy.method, policy.env_step, policy.seed, policy.run) == ("protogoal", 7, 3, "r")
    # node 0 --reach(a & !c)--> 1 --reach(b) / reach(c)--> 2 ;  0 --reach(a & c) / reach(b)--> 2
    compiled = compile_formula("F (a & F c) | F b", GoalSpace.FULL, propositions=PROPS)
    crafted = {"a": 0.3, "b": 0.6, "c": 0.9}  # value of a goal = that of its (single) reach literal's proposition

    def values(obs: np.ndarray, goals: list[Goal], label: frozenset[str]) -> np.ndarray:
        strengthened = [ex.policy_goal(g, label) for g in goals]
        return np.array([max(crafted[p] if v else 0.0 for p, v in g.reach) for g in strengthened if g is not None])

    policy.style.values = values  # type: ignore[attr-defined]
    env = gym.make("ltlx/Toy-v0")
    o, _ = env.reset(seed=0)
    env.close()
    obs = np.asarray(o)[None]
    policy.reset(0, compiled, obs[0], _label())
    # nothing holds, so no goal is strengthened: reach(a & c) (0.9, via c) beats reach(b) (0.6) and reach(a & !c) (0.3)
    assert policy.current_goal(0) == Goal.of(reach={"a": True, "c": True}, maintain={"b": False})
    assert policy.last[0].edge == (0, 2)
    policy.act(obs, _label()[None])  # the reset state was read already
    policy.act(obs, _label()[None])  # step 1 at node 0
    policy.act(obs, _label()[None])  # step 2: budget 2 spent → excluded, re-pick
    assert policy.last[0].event is Event.TIMEOUT and policy.current_goal(0) == Goal.of(reach={"b": True}, maintain={"a": False})
    policy.act(obs, _label("a")[None])  # a & !c & !b: the automaton moves to node 1 (not the picked 0 → 2) → re-pick there
    assert policy.last[0].node == 1 and policy.last[0].event is Event.OFF_PLAN
    assert policy.current_goal(0) == Goal.of(reach={"c": True}, maintain={"b": False})  # c (0.9) over b (0.6)
    policy.act(obs, _label("c")[None])
    assert policy.last[0].event is Event.ACCEPTED and policy.last[0].done
    assert policy.act(obs, _label("c")[None]).shape == (1,)  # keeps acting after the end


@pytest.mark.slow
def test_protogoal_learns_the_toy_suite(tmp_path: Path) -> None:
    registry = load_registry()
    config = registry.experiment("toy-protogoal", [f"total_steps={TOY_STEPS}", f"checkpoint_every={TOY_STEPS}", f"eval_every={TOY_STEPS}"])
    run = create_run_dir(tmp_path, config, argv=["test"])
    result = train_explorer(config, run_dir=run)
    assert result.finished and (run / "policy.pt").is_file() and (run / "hypotheses.csv").is_file()
    policy = load_task_policy(run)
    assert policy.method == "protogoal" and policy.env_step == TOY_STEPS
    rows = evaluate_suite(policy, registry.suite("toy"), episodes=40, seed=0, goal_space=config.task_graph.goal_space)
    success = float(np.mean([r.success for r in rows]))
    assert success >= TOY_SUCCESS, success
    assert {r.method for r in rows} == {"protogoal"}
    loaded, cfg = load_run_policy(run)
    assert isinstance(loaded, ProtoGoalTaskPolicy) and cfg.method == "protogoal"



def _crafted_policy(budget: int) -> ProtoGoalTaskPolicy:
    """A policy on a fresh explorer whose goal values are those of the goal's reach proposition."""
    ex = _explorer()
    policy = ProtoGoalTaskPolicy(ex, edge_step_budget=budget)
    crafted = {"a": 0.3, "b": 0.6, "c": 0.9}

    def values(obs: np.ndarray, goals: list[Goal], label: frozenset[str]) -> np.ndarray:
        return np.array([max(crafted[p] if v else 0.0 for p, v in g.reach) for g in goals])

    policy.style.values = values  # type: ignore[attr-defined]
    return policy


def test_exclusions_and_their_one_retry_last_one_node_visit() -> None:
    policy = _crafted_policy(budget=1)
    # node 0: reach(a & c) → 2 (0.9), reach(b) → 2 (0.6), reach(a & !c) → 1 (0.3); node 1: reach(c) (0.9), reach(b) (0.6)
    compiled = compile_formula("F (a & F c) | F b", GoalSpace.FULL, propositions=PROPS)
    obs = np.zeros((1, *policy.agent.obs_shape), dtype=np.float32)  # type: ignore[attr-defined]
    policy.reset(0, compiled, obs[0], _label())
    policy.act(obs, _label()[None])  # the reset state
    seen = [policy.last[0].edge]
    for _ in range(6):  # budget 1: every step at node 0 times the pick out
        policy.act(obs, _label()[None])
        seen.append(policy.last[0].edge)
    # best first, each excluded in turn, all cleared once, then nothing is left at node 0
    assert seen == [(0, 2), (0, 2), (0, 1), (0, 2), (0, 2), (0, 1), None]
    assert policy.last[0].event is Event.NO_PLAN and policy.last[0].done

    policy.reset(0, compiled, obs[0], _label())
    policy.act(obs, _label()[None])
    for _ in range(5):  # use up node 0's retry once more, ending on reach(a & !c)
        policy.act(obs, _label()[None])
    assert dict(policy.current_goal(0).reach) == {"a": True, "c": False}  # type: ignore[union-attr]
    policy.act(obs, _label("a")[None])  # to node 1: a fresh visit, with its own retry
    goals = [policy.current_goal(0)]
    for _ in range(4):
        policy.act(obs, _label("a")[None])
        goals.append(policy.current_goal(0))
    c, b = Goal.of(reach={"c": True}), Goal.of(reach={"b": True})
    assert [g if g is None else Goal.of(reach=dict(g.reach)) for g in goals] == [c, b, c, b, None]


def test_each_sub_env_keeps_its_own_state_and_goal_across_episodes() -> None:
    policy = _crafted_policy(budget=5)
    compiled = compile_formula("F b", GoalSpace.FULL, propositions=PROPS)
    obs = np.zeros((2, *policy.agent.obs_shape), dtype=np.float32)  # type: ignore[attr-defined]
    policy.reset(0, compiled, obs[0], _label())
    policy.reset(1, compiled, obs[1], ("a",))  # names are read as well as bool rows
    assert policy.envs[1].label == {"a"} and policy.envs[0].fresh and policy.envs[1].fresh
    first = policy.envs[0].goal_vec.copy()
    assert first.any()
    moved = np.ones_like(obs)
    policy.act(moved, np.stack([_label(), _label("a")]))  # reset states: nothing advances
    assert not policy.envs[0].fresh and not policy.envs[0].obs.any()
    policy.act(moved, np.stack([_label("c"), _label("a")]))
    assert policy.envs[0].label == {"c"} and policy.envs[0].obs.all() and policy.last[0].event is Event.CONTINUE
    # a new episode of sub-env 0 that is accepted at once acts on with the goal it had
    policy.reset(0, compiled, obs[0], _label("b"))
    assert policy.last[0].event is Event.ACCEPTED and policy.current_goal(0) is None
    np.testing.assert_array_equal(policy.envs[0].goal_vec, first)
    assert policy.last[1].event is Event.CONTINUE  # sub-env 1 is untouched


def test_bandit_tasks_take_their_ids_from_the_explorer() -> None:
    ex = _explorer()
    rng = np.random.default_rng(0)
    ids = [ex.start_task(0, np.zeros(1), _label(), rng, step=0).hypothesis.id for _ in range(3)]
    assert ids == [0, 1, 2] and ex.next_id == 3 and ex.sampled == 3
