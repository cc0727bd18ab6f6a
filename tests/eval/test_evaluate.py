"""evaluate_suite on the toy grid with real policies that need no training (oracle, random)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from ltlx.config.registry import load_registry
from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.eval.evaluate import SuiteCompileError, episode_specs, evaluate_suite
from ltlx.eval.policies import OraclePolicy, RandomPolicy
from ltlx.eval.stats import discounted_return
from ltlx.ltl.formula import ap, op, to_spot
from ltlx.ltl.progression import PrefixOracle, progress
from ltlx.taskgraph.compile import compile_formula

SUITES = Path(__file__).resolve().parents[2] / "ltlx" / "registry" / "suites"
SUITE = load_registry(SUITES).suite("toy")  # the suites alone: independent of experiment entries
a, b, c = ap("a"), ap("b"), ap("c")
# The toy suite's formulas as trees, for the independent judge (formula progression, no automaton).
TREES = {
    "toy-reach-a": op("F", a),
    "toy-avoid-b-until-a": op("U", op("Not", b), a),
    "toy-seq-ab": op("F", op("And", a, op("F", b))),
    "toy-avoid-c-seq-ba": op("U", op("Not", c), op("And", b, op("F", a))),
    "toy-chain-abc": op("F", op("And", a, op("F", op("And", b, op("F", c))))),
    "toy-until-2": op("U", op("Not", b), op("And", a, op("U", op("Not", c), b))),
    "toy-avoid-a-until-c": op("U", op("Not", a), c),
    "toy-seq-cb-avoid-a": op("U", op("Not", a), op("And", c, op("U", op("Not", a), b))),
}


def test_episode_plan_takes_tasks_in_turn_and_shifts_layouts_per_repeat() -> None:
    specs = episode_specs(SUITE, 20)
    n = len(SUITE.tasks)
    assert [s.episode for s in specs] == list(range(20))
    assert [s.task.name for s in specs[:n]] == [t.name for t in SUITE.tasks]
    assert [s.layout_seed for s in specs[:n]] == [t.layout_seed for t in SUITE.tasks]  # the suite's fixed layouts
    assert specs[n + 2].task is SUITE.tasks[2] and specs[n + 2].layout_seed == SUITE.tasks[2].layout_seed + 1


def test_oracle_solves_every_toy_task_and_rows_carry_the_metadata() -> None:
    rows = evaluate_suite(OraclePolicy(seed=4), SUITE, episodes=3 * len(SUITE.tasks), seed=0, num_envs=5)
    assert [r.episode for r in rows] == list(range(24))
    assert all(r.success and not r.violation for r in rows)
    assert all(r.discounted_return == pytest.approx(SUITE.gamma ** (r.steps - 1)) for r in rows)
    assert {(r.run, r.method, r.seed, r.env_step, r.suite) for r in rows} == {("oracle", "oracle", 4, 0, "toy")}
    assert all(1 <= r.steps <= 30 for r in rows)


def test_random_policy_is_deterministic_for_a_fixed_seed() -> None:
    space = gym.spaces.Discrete(4)
    first = evaluate_suite(RandomPolicy(space), SUITE, episodes=16, seed=7, num_envs=4)
    again = evaluate_suite(RandomPolicy(space), SUITE, episodes=16, seed=7, num_envs=4)
    other = evaluate_suite(RandomPolicy(space), SUITE, episodes=16, seed=8, num_envs=4)
    assert first == again
    assert [(r.success, r.violation, r.steps) for r in first] != [(r.success, r.violation, r.steps) for r in other]
    assert any(r.violation for r in first) and any(r.success for r in first)


def test_oracle_rows_do_not_depend_on_the_number_of_sub_envs() -> None:
    one = evaluate_suite(OraclePolicy(), SUITE, episodes=10, seed=0, num_envs=1)
    many = evaluate_suite(OraclePolicy(), SUITE, episodes=10, seed=0, num_envs=6)
    assert one == many


class _Recording:
    """A random policy that records, per started episode, the formula, first observation and actions."""

    method, env_step, seed, run = "recording", 0, 0, "recording"

    def __init__(self, num_envs: int) -> None:
        self.rng = np.random.default_rng(11)
        self.current: dict[int, dict] = {}
        self.episodes: list[dict] = []

    def reset(self, i, compiled, obs_i, label_i) -> None:  # type: ignore[no-untyped-def]
        self.current[i] = {"formula": compiled.formula, "obs": np.array(obs_i), "actions": []}
        self.episodes.append(self.current[i])

    def act(self, obs, labels):  # type: ignore[no-untyped-def]
        actions = self.rng.integers(0, 4, size=len(obs))
        for i, ep in self.current.items():
            ep["actions"].append(int(actions[i]))
        return actions


def test_scoring_agrees_with_an_independent_replay_judged_by_progression() -> None:
    for task in SUITE.tasks:  # the trees are the suite's formulas
        assert compile_formula(to_spot(TREES[task.name])).normalized == compile_formula(task.formula).normalized
    policy = _Recording(3)
    rows = evaluate_suite(policy, SUITE, episodes=40, seed=0, num_envs=3)
    checked = 0
    for row in rows:
        task = next(t for t in SUITE.tasks if t.name == row.task)
        env = gym.make("ltlx/Toy-v0")
        obs, info = env.reset(seed=row.layout_seed)
        matches = [e for e in policy.episodes if e["formula"] == task.formula and np.array_equal(e["obs"], obs)]
        judge = PrefixOracle(TREES[task.name], alphabet=("a", "b", "c"))
        state = judge.run([frozenset(info["label"])])[-1]
        if judge.is_good(state) or judge.is_bad(state):
            assert row.steps == 0 and row.success == judge.is_good(state)
            continue
        assert len(matches) == 1
        steps, outcome = 0, (False, False)
        for action in matches[0]["actions"]:
            obs, _, terminated, truncated, info = env.step(action)
            steps += 1
            state = progress(state, frozenset(info["label"]))
            if judge.is_good(state) or judge.is_bad(state):
                outcome = (judge.is_good(state), judge.is_bad(state))
                break
            if terminated or truncated:
                break
        assert (row.success, row.violation, row.steps) == (*outcome, steps), row
        assert row.discounted_return == discounted_return(*outcome, steps, SUITE.gamma)
        checked += 1
    assert checked >= 30 and any(r.violation for r in rows) and any(r.success for r in rows)


def test_a_formula_over_foreign_propositions_is_a_one_line_error() -> None:
    suite = TaskSuite(name="bad", description="", env="toy", gamma=0.9, tasks=(SuiteTask(name="t", formula="F zz", layout_seed=0),))
    with pytest.raises(SuiteCompileError, match=r"suite 'bad', task 't': .*unknown proposition zz"):
        evaluate_suite(OraclePolicy(), suite, episodes=1, seed=0)


def test_a_step_cap_ends_episodes_as_failures() -> None:
    rows = evaluate_suite(OraclePolicy(), SUITE, episodes=8, seed=0, max_steps=2)
    assert all(r.steps <= 2 for r in rows)
    capped = [r for r in rows if not r.success]
    assert capped and all(r.steps == 2 and not r.violation and r.discounted_return == 0.0 for r in capped)
