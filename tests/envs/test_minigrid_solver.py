"""The scripted solver: its model matches the env, its plans are optimal and complete the task, and
the task formula (compiled by ltlx) accepts the label traces of those plans."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import ltlx.envs.registry  # noqa: F401  (registers the id)
from ltlx.envs.minigrid import TASK_FORMULA, Action
from ltlx.envs.minigrid.solver import is_solved, read_state, solve, solve_state, successor

ENV_ID = "ltlx/MiniGrid-TwoKeysTwoDoors-v0"
TASK_PROPS = ("holding_red_key", "holding_green_key", "red_door_unlocked", "green_door_unlocked")


def solved_traces(seeds: range) -> list[tuple[int, list[Action], list[tuple[str, ...]]]]:
    """Run the solver's plan for each seed; return (seed, plan, labels from reset to the end)."""
    env = gym.make(ENV_ID, observation="symbolic")
    out = []
    for seed in seeds:
        _, info = env.reset(seed=seed)
        plan = solve(env)
        labels = [info["label"]]
        for i, action in enumerate(plan):
            _, reward, terminated, truncated, info = env.step(action)
            labels.append(info["label"])
            last = i == len(plan) - 1
            assert terminated is last and reward == (1.0 if last else 0.0), (seed, i)
            assert not truncated, seed
        out.append((seed, plan, labels))
    return out


@pytest.fixture(scope="module")
def traces_100() -> list[tuple[int, list[Action], list[tuple[str, ...]]]]:
    return solved_traces(range(100))


def test_solver_solves_100_seeds_within_max_steps(traces_100) -> None:
    max_steps = gym.make(ENV_ID).unwrapped.max_steps
    lengths = [len(plan) for _, plan, _ in traces_100]
    assert len(lengths) == 100
    assert max(lengths) < max_steps / 4  # "well under": a competent agent has a wide margin
    # Every plan must drop a key: the one-item inventory forces it.
    assert all(Action.DROP in plan for _, plan, _ in traces_100)


def test_label_traces_satisfy_the_task_formula_directly(traces_100) -> None:
    # The formula is a conjunction of F p: satisfied exactly when each p holds at some step.
    for seed, _, labels in traces_100:
        for p in TASK_PROPS:
            assert any(p in lab for lab in labels), (seed, p)
        # ... and not before the final step (the env ends the episode as soon as it holds).
        assert not all(any(p in lab for lab in labels[:-1]) for p in TASK_PROPS), seed


@pytest.mark.spot
def test_compiled_task_automaton_accepts_the_solver_traces(traces_100) -> None:
    from ltlx.taskgraph.compile import compile_formula

    automaton = compile_formula(TASK_FORMULA).automaton
    for seed, _, labels in traces_100:
        state = automaton.initial
        for i, lab in enumerate(labels):
            assert state not in automaton.rejecting, (seed, i)
            state = automaton.step(state, frozenset(lab))
            if i == len(labels) - 2:
                assert state not in automaton.accepting, seed  # not satisfied one step early
        assert state in automaton.accepting, seed


def test_model_successor_matches_env_step_on_random_walks() -> None:
    env = gym.make(ENV_ID, observation="symbolic")
    for seed in range(6):
        env.reset(seed=seed)
        layout, state = read_state(env)
        rng = np.random.default_rng(seed)
        for t in range(500):
            action = Action(int(rng.integers(7)))
            expected = successor(layout, state, action)
            *_, terminated, truncated, _ = env.step(action)
            layout_now, state = read_state(env)
            assert layout_now == layout
            assert state == expected, (seed, t, action.name)
            assert terminated == is_solved(state)
            if terminated or truncated:
                break


def _bfs_length(layout, start) -> int:
    dist = {start: 0}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if is_solved(s):
            return dist[s]
        for action in Action:
            t = successor(layout, s, action)
            if t not in dist:
                dist[t] = dist[s] + 1
                queue.append(t)
    raise AssertionError("unsolvable")


@pytest.mark.parametrize("seed", [0, 11, 42])
def test_plans_are_optimal_against_breadth_first_search(seed: int) -> None:
    env = gym.make(ENV_ID, observation="symbolic")
    env.reset(seed=seed)
    layout, start = read_state(env)
    assert len(solve_state(layout, start)) == _bfs_length(layout, start)


def test_solver_finishes_from_mid_episode_states() -> None:
    env = gym.make(ENV_ID, observation="symbolic")
    rng = np.random.default_rng(3)
    for seed in range(10):
        env.reset(seed=seed)
        for _ in range(40):  # wander (and maybe pick up, drop, toggle) first
            env.step(int(rng.integers(7)))
        if env.unwrapped.task_done:
            continue
        terminated = False
        for action in solve(env):
            _, _, terminated, _, _ = env.step(action)
        assert terminated, seed


def test_solver_reports_exhausted_search() -> None:
    env = gym.make(ENV_ID, observation="symbolic")
    env.reset(seed=0)
    with pytest.raises(RuntimeError):
        solve(env, max_expansions=3)


def test_experiment_suite_records_the_task_on_solved_layouts() -> None:
    path = Path(__file__).parents[2] / "ltlx" / "registry" / "suites" / "minigrid.yaml"
    suite = yaml.safe_load(path.read_text())["suites"]["minigrid-unlock"]
    assert suite["env"] == "minigrid"
    assert {t["formula"] for t in suite["tasks"]} == {TASK_FORMULA}
    seeds = [t["layout_seed"] for t in suite["tasks"]]
    assert len(set(seeds)) == len(seeds) == 20
    assert set(seeds) <= set(range(100))  # the layouts test_solver_solves_100_seeds proves solvable
