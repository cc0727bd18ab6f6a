"""A small stand-alone evaluation loop for the baselines' TaskPolicies (the automaton is the judge)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import ltlx.envs.registry  # noqa: F401  (registers the toy ids)
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import GoalSpace
from ltlx.ltl.labels import LabelCodec

TOY_PROPS = ("a", "b", "c")
CODEC = LabelCodec(TOY_PROPS)


def toy_tasks(count: int, seed: int) -> list[tuple[str, int]]:
    """`!x U y` over distinct toy propositions, with a layout seed each."""
    rng = np.random.default_rng(seed)
    tasks = []
    for k in range(count):
        x, y = rng.choice(TOY_PROPS, size=2, replace=False)
        tasks.append((f"!{x} U {y}", 10_000 + seed * 1000 + k))
    return tasks


def run_tasks(policy: Any, gym_id: str, tasks: list[tuple[str, int]], *, num_envs: int = 8, max_steps: int = 50) -> dict[str, float]:
    """Success / violation rates of `policy` on (formula, layout seed) tasks."""
    env = gym.vector.SyncVectorEnv([lambda: gym.make(gym_id) for _ in range(num_envs)], autoreset_mode=AutoresetMode.DISABLED)
    outcomes: list[int] = []
    for start in range(0, len(tasks), num_envs):
        batch = tasks[start : start + num_envs]
        seeds = [s for _, s in batch] + [0] * (num_envs - len(batch))
        obs, info = env.reset(seed=seeds)
        labels = CODEC.matrix(info["label"], num_envs)
        compiled = [compile_formula(f, GoalSpace.FULL) for f, _ in batch] + [compile_formula(batch[0][0], GoalSpace.FULL)] * (num_envs - len(batch))
        nodes, result = [], np.zeros(num_envs, dtype=int)
        for i, c in enumerate(compiled):
            policy.reset(i, c, obs[i], labels[i])
            nodes.append(c.automaton.step(c.automaton.initial, [p for p, v in zip(TOY_PROPS, labels[i], strict=True) if v]))
        for i, c in enumerate(compiled):
            result[i] = 1 if nodes[i] in c.task_graph.goal_nodes else -1 if nodes[i] in c.task_graph.rejecting else 0
        for _ in range(max_steps):
            if (result != 0).all():
                break
            obs, _, _, _, info = env.step(policy.act(obs, labels))
            labels = CODEC.matrix(info["label"], num_envs)
            for i, c in enumerate(compiled):
                if result[i] == 0:
                    nodes[i] = c.automaton.step(nodes[i], [p for p, v in zip(TOY_PROPS, labels[i], strict=True) if v])
                    result[i] = 1 if nodes[i] in c.task_graph.goal_nodes else -1 if nodes[i] in c.task_graph.rejecting else 0
        outcomes.extend(result[: len(batch)])
    out = np.array(outcomes)
    return {"success_rate": float((out > 0).mean()), "violation_rate": float((out < 0).mean())}
