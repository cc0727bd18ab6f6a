"""The loop guard: an action already taken in an observation during the current pursuit is not taken
there again (`agent.dqn.loop_guard`, `ltlx.agents.self_loops.LoopGuard`)."""

from __future__ import annotations

import numpy as np
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.self_loops import LoopGuard

A, B = np.zeros(4, np.float32), np.ones(4, np.float32)
G1, G2 = np.array([1, 0], np.float32), np.array([0, 1], np.float32)


def test_actions_taken_in_an_observation_are_ruled_out_there_for_the_rest_of_the_pursuit() -> None:
    guard = LoopGuard(num_actions=3)
    obs, goals = np.stack([A, A]), np.stack([G1, G1])
    assert not guard.banned(obs, goals).any()
    guard.record(obs, np.array([1, 2]))
    # both rows move on to B and come back to A: what they did in A is ruled out there, not in B
    assert not guard.banned(np.stack([B, B]), goals).any()
    guard.record(np.stack([B, B]), np.array([0, 0]))
    assert guard.banned(obs, goals).tolist() == [[False, True, False], [False, False, True]]
    guard.record(obs, np.array([0, 0]))
    assert guard.banned(obs, goals).tolist() == [[True, True, False], [True, False, True]]
    guard.record(obs, np.array([2, 1]))
    # every action has now been taken in A: its record starts afresh
    assert not guard.banned(obs, goals).any()


def test_a_new_goal_or_a_new_episode_is_a_new_pursuit() -> None:
    guard = LoopGuard(num_actions=3)
    obs = np.stack([A, A, A])
    guard.banned(obs, np.stack([G1, G1, G1]))
    guard.record(obs, np.array([0, 0, 0]))
    guard.forget(np.array([2]))
    banned = guard.banned(obs, np.stack([G1, G2, G1]))  # row 1's goal changed, row 2's episode restarted
    assert banned[:, 0].tolist() == [True, False, False]


def _agent(**options: object):  # type: ignore[no-untyped-def]
    cfg = DQNConfig(hidden=(8,), eps_start=0.0, eps_end=0.0, **options)  # type: ignore[arg-type]
    agent = make_dqn((4,), goal_dim=2, num_actions=4, config=cfg)
    with torch.no_grad():  # a Q-network whose preference is 0 > 1 > 2 > 3 everywhere
        for p in agent.q_net.parameters():
            p.zero_()
        agent.q_net.head[-1].bias.copy_(torch.tensor([1.0, 0.5, 0.2, 0.1]))
    return agent


def test_dqn_with_the_loop_guard_tries_the_next_best_action_where_it_went_round() -> None:
    goal = G1[None]
    # A two-view loop: whatever it does, the sub-env alternates between A and B.
    plain, guarded = _agent(), _agent(loop_guard=True)
    views = [A, B] * 4
    assert [int(plain.act(v[None], goal, explore=False, step=0)[0]) for v in views] == [0] * 8
    assert [int(guarded.act(v[None], goal, explore=False, step=0)[0]) for v in views] == [0, 0, 1, 1, 2, 2, 3, 3]
    guarded.forget(np.array([0]))  # a new episode: the greedy action again
    assert int(guarded.act(A[None], goal, explore=False, step=0)[0]) == 0


def test_an_evaluation_between_training_steps_leaves_the_training_rows_records_alone() -> None:
    agent, goal = _agent(loop_guard=True), G1[None]
    assert int(agent.act(A[None], goal, explore=True, step=0)[0]) == 0  # ε is 0: greedy, as a training step
    for view in (A, B, A, B):  # an evaluation of the same row, on other episodes
        agent.act(view[None], goal, explore=False, step=0)
    assert int(agent.act(A[None], goal, explore=True, step=0)[0]) == 1  # training's own record: 0 was taken in A
    assert "loops" not in agent.state_dict()  # pursuits end with their loop's chunk: nothing to save


def test_with_both_guards_an_unchanged_observation_never_leaves_every_action_ruled_out() -> None:
    agent = _agent(loop_guard=True, self_loop_guard=True)
    goal = G1[None]
    # the observation never changes: each action is tried once, then the loop guard's record
    # starts afresh while the self-loop rule still holds the last action back
    taken = [int(agent.act(A[None], goal, explore=False, step=0)[0]) for _ in range(6)]
    assert taken[:4] == [0, 1, 2, 3] and taken[4] != 3 and len(set(taken)) == 4
