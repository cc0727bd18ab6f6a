"""The self-loop guard: an action that left an observation unchanged is not taken again in it."""

from __future__ import annotations

import numpy as np
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.self_loops import SelfLoopGuard
from ltlx.envs.minigrid.actions import Action
from ltlx.envs.minigrid.two_keys import TwoKeysTwoDoorsEnv


def test_an_action_that_changed_nothing_is_ruled_out_until_the_observation_changes() -> None:
    guard = SelfLoopGuard(num_actions=3)
    a, b = np.zeros((2, 4)), np.ones((2, 4))
    assert not guard.banned(a).any()
    guard.record(a, np.array([1, 2]))
    # row 0 stayed put (action 1 did nothing there), row 1 moved on
    ruled = guard.banned(np.stack([a[0], b[1]]))
    assert ruled.tolist() == [[False, True, False], [False, False, False]]
    guard.record(np.stack([a[0], b[1]]), np.array([0, 0]))
    ruled = guard.banned(np.stack([a[0], b[1]]))
    assert ruled.tolist() == [[True, True, False], [True, False, False]]
    guard.record(np.stack([a[0], b[1]]), np.array([2, 1]))
    # row 0: every action has now done nothing there, so the rule lifts; row 1 changed: cleared
    assert guard.banned(np.stack([a[0], a[1]])).tolist() == [[False, False, False], [False, False, False]]


def test_a_batch_of_another_size_starts_afresh() -> None:
    guard = SelfLoopGuard(num_actions=2)
    guard.record(np.zeros((2, 3)), np.array([0, 0]))
    assert guard.banned(np.zeros((3, 3))).shape == (3, 2)
    assert not guard.banned(np.zeros((3, 3))).any()


def _agent(guard: bool, eps: float = 0.0):  # type: ignore[no-untyped-def]
    cfg = DQNConfig(hidden=(8,), eps_start=eps, eps_end=eps, self_loop_guard=guard)
    agent = make_dqn((4,), goal_dim=2, num_actions=4, config=cfg)
    with torch.no_grad():  # a Q-network whose greedy action is always 0
        for p in agent.q_net.parameters():
            p.zero_()
        agent.q_net.head[-1].bias.copy_(torch.tensor([1.0, 0.5, 0.2, 0.1]))
    return agent


def test_dqn_with_the_guard_moves_to_the_next_best_action_in_an_unchanged_state() -> None:
    obs, goal = np.zeros((1, 4), np.float32), np.zeros((1, 2), np.float32)
    plain, guarded = _agent(False), _agent(True)
    assert [int(plain.act(obs, goal, explore=False, step=0)[0]) for _ in range(3)] == [0, 0, 0]
    assert [int(guarded.act(obs, goal, explore=False, step=0)[0]) for _ in range(4)] == [0, 1, 2, 3]
    moved = np.ones((1, 4), np.float32)
    assert int(guarded.act(moved, goal, explore=False, step=0)[0]) == 0


def test_random_actions_avoid_ruled_out_ones_and_the_rule_survives_a_checkpoint() -> None:
    torch.manual_seed(0)
    obs, goal = np.zeros((64, 4), np.float32), np.zeros((64, 2), np.float32)
    agent = _agent(True, eps=1.0)
    first = agent.act(obs, goal, explore=True, step=0)
    second = agent.act(obs, goal, explore=True, step=0)
    assert (first != second).all()
    restored = _agent(True, eps=0.0)
    restored.load_state_dict(agent.state_dict())
    greedy = restored.act(obs, goal, explore=False, step=0)
    # rows whose first two actions did not include 0 still take 0; the others the next best allowed
    expected = [min({0, 1, 2, 3} - {int(a), int(b)}) for a, b in zip(first, second, strict=True)]
    assert greedy.tolist() == expected


def test_minigrid_greedy_policy_stuck_on_a_wall_is_freed() -> None:
    env = TwoKeysTwoDoorsEnv(layout="reference", observation="symbolic")
    obs, _ = env.reset(seed=0)
    agent = make_dqn(obs.shape, goal_dim=2, num_actions=7, config=DQNConfig(hidden=(8,), self_loop_guard=True))
    with torch.no_grad():  # always prefers FORWARD, then PICKUP, then turning left
        for p in agent.q_net.parameters():
            p.zero_()
        bias = torch.full((7,), -1.0)
        bias[[Action.FORWARD, Action.PICKUP, Action.TURN_LEFT]] = torch.tensor([1.0, 0.5, 0.2])
        agent.q_net.head[-1].bias.copy_(bias)
    goal = np.zeros((1, 2), np.float32)
    seen = {obs.tobytes()}
    for _ in range(60):
        obs, *_ = env.step(int(agent.act(obs[None], goal, explore=False, step=0)[0]))
        seen.add(obs.tobytes())
    # without the guard FORWARD runs into the first wall and stays there: two or so views at most
    assert len(seen) > 4
