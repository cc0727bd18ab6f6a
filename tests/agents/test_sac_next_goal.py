"""SAC conditioned on the next goal as well (`agent.sac.next_goal_share`): how the pair is read,
what an achieved goal is worth when another follows, and that a learner without it is unchanged."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ltlx.agents.build import build_learner
from ltlx.agents.config import SACConfig
from ltlx.agents.networks import pair_goals
from ltlx.agents.sac import make_sac
from ltlx.buffers.replay import Batch
from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

INFO = ENVS["zones"]
LAYOUT = GoalLayout(INFO.propositions, GoalSpace.FULL)
OBS_DIM = 76


def _agent(share: float, goal_inputs: str = "propositions", seed: int = 0, weight: float = 1.0):  # type: ignore[no-untyped-def]
    torch.manual_seed(seed)
    cfg = SACConfig(goal_inputs=goal_inputs, next_goal_share=share, next_goal_weight=weight, hidden=(32, 32))
    return make_sac(OBS_DIM, LAYOUT.dim, 2, cfg, obs_scale=INFO.observation_scale(OBS_DIM), proposition_inputs=INFO.proposition_inputs)


def _obs(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(0, 1, (n, OBS_DIM)).astype(np.float32)


GOALS = [Goal.of(reach={"R": True}), Goal.of(reach={"W": True}, maintain={"J": False}), Goal.of(reach={"Y": True}), Goal.of(reach={"J": False})]


def test_the_pair_gives_each_proposition_its_entries_of_both_goals_side_by_side() -> None:
    goal = torch.tensor([[1.0, 2.0, 3.0, 4.0]])  # two propositions, two goal types each
    nxt = torch.tensor([[5.0, 6.0, 7.0, 8.0]])
    assert pair_goals(goal, nxt, 2).tolist() == [[1.0, 2.0, 5.0, 6.0, 3.0, 4.0, 7.0, 8.0]]
    assert pair_goals(goal, nxt, 1).tolist() == [[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]]
    assert pair_goals(goal, None, 2).tolist() == [[1.0, 2.0, 0.0, 0.0, 3.0, 4.0, 0.0, 0.0]]


def test_a_learner_without_next_goal_inputs_keeps_its_networks_and_refuses_a_next_goal() -> None:
    plain = _agent(0.0)
    assert not plain.reads_next_goal and plain.critic.goal_dim == LAYOUT.dim
    goals = LAYOUT.encode_many(GOALS)
    with pytest.raises(ValueError, match="next_goal_weight"):
        SACConfig(next_goal_weight=0.0)
    with pytest.raises(ValueError, match="next_goal_share"):
        plain.act(_obs(4), goals, explore=False, step=0, next_goal=goals)
    paired = _agent(0.5)
    assert paired.reads_next_goal and paired.critic.goal_dim == 2 * LAYOUT.dim


@pytest.mark.parametrize("goal_inputs", ["propositions", "flat"])
def test_no_next_goal_reads_as_all_zeros_and_the_spec_rebuilds_the_learner(goal_inputs: str) -> None:
    agent = _agent(0.5, goal_inputs)
    obs, goals = _obs(4), LAYOUT.encode_many(GOALS)
    nxt = LAYOUT.encode_many(GOALS[1:] + GOALS[:1])
    np.testing.assert_array_equal(agent.act(obs, goals, explore=False, step=0), agent.act(obs, goals, explore=False, step=0, next_goal=np.zeros_like(goals)))
    assert not np.allclose(agent.value(obs, goals), agent.value(obs, goals, nxt))
    spec = agent.spec()
    assert spec["goal_dim"] == LAYOUT.dim and spec["config"]["next_goal_share"] == 0.5
    rebuilt = build_learner(spec, "cpu")
    rebuilt.load_state_dict(agent.state_dict())
    np.testing.assert_allclose(rebuilt.value(obs, goals, nxt), agent.value(obs, goals, nxt), rtol=1e-6)
    # LSPI's frozen features read a goal alone as a pair with no next goal
    features = agent.frozen_features()
    z = torch.as_tensor(obs)
    g = torch.as_tensor(goals[:1])
    alone = features(z, g)
    torch.testing.assert_close(alone, rebuilt.frozen_features()(z, g))
    assert not torch.allclose(alone, features(z, torch.as_tensor(goals[1:2])))


def test_renaming_the_propositions_in_both_goals_changes_no_value() -> None:
    agent = _agent(0.5)
    obs, goals = _obs(8, 1), LAYOUT.encode_many(GOALS * 2)
    nxt = LAYOUT.encode_many((GOALS[2:] + GOALS[:2]) * 2)
    order = [2, 3, 1, 0]
    renamed = obs.copy()
    for k, src in enumerate(order):
        (a, b), (c, d) = INFO.proposition_inputs[k], INFO.proposition_inputs[src]
        renamed[:, a:b] = obs[:, c:d]

    def rename(g: np.ndarray) -> np.ndarray:
        return g.reshape(len(g), -1, len(LAYOUT.types))[:, order].reshape(len(g), -1)

    np.testing.assert_allclose(agent.value(renamed, rename(goals), rename(nxt)), agent.value(obs, goals, nxt), rtol=1e-5, atol=1e-6)


def _batch(reward: list[float], terminal: list[bool], seed: int = 0, paired: list[bool] | None = None) -> Batch[torch.Tensor]:
    """Rows with GOALS in turn; where `paired`, the next goal is the following row's goal."""
    n = len(reward)
    rng = np.random.default_rng(seed)
    goals = LAYOUT.encode_many([GOALS[k % len(GOALS)] for k in range(n)])
    nxt = np.where(np.asarray(paired if paired is not None else [True] * n)[:, None], np.roll(goals, -1, axis=0), 0.0)
    return Batch(
        obs=_obs(n, seed), action=rng.uniform(-1, 1, (n, 2)).astype(np.float32), next_obs=_obs(n, seed + 1), goal=goals,
        reward=np.asarray(reward, dtype=np.float32), terminal=np.asarray(terminal), relabelled=np.zeros(n, dtype=bool),
        index=np.arange(n), steps=np.ones(n, dtype=np.int64), next_goal=nxt.astype(np.float32),
    ).to_torch("cpu")  # fmt: skip


@pytest.mark.parametrize("weight", [1.0, 0.5])
def test_an_achieved_goal_is_worth_what_the_next_goal_is_worth_where_it_was_achieved(weight: float) -> None:
    agent = _agent(0.5, weight=weight)
    paired_rows = [True, True, True, True, True, True, False, True]
    batch = _batch([1.0, 0.9, -1.0, 0.0, 1.0, 0.0, 0.9, -1.0], [True, True, True, False, True, False, True, True], paired=paired_rows)
    paired, reward = agent._with_next_goals(batch, batch.next_obs)
    n, props = len(batch.goal), len(LAYOUT.propositions)
    halves = paired.reshape(n, props, 2, -1)
    torch.testing.assert_close(halves[:, :, 0].reshape(n, -1), batch.goal)
    torch.testing.assert_close(halves[:, :, 1].reshape(n, -1), batch.next_goal)
    # the target critic is still the critic's copy: V(s', g') is the learner's own value
    follow_on = agent.value(batch.next_obs.numpy(), batch.next_goal.numpy())
    expected = batch.reward.numpy().copy()
    arrived = (expected > 0) & batch.terminal.numpy() & np.asarray(paired_rows)
    expected[arrived] *= 1.0 - weight + weight * np.clip(follow_on[arrived], -1.0, 1.0)
    np.testing.assert_allclose(reward.numpy(), expected, rtol=1e-5, atol=1e-6)
    assert reward[6] == pytest.approx(0.9)  # no next goal: the success as it was
    assert (reward.numpy()[[2, 7]] == -1.0).all() and (reward.numpy()[[3, 5]] == 0.0).all()
    assert not np.allclose(reward.numpy()[arrived], batch.reward.numpy()[arrived])


def test_a_batch_without_next_goals_trains_every_row_on_its_goal_alone() -> None:
    agent = _agent(0.5)
    batch = _batch([1.0, 0.0, 1.0, -1.0], [True, False, True, True])._replace(next_goal=None)
    paired, reward = agent._with_next_goals(batch, batch.next_obs)
    torch.testing.assert_close(reward, batch.reward)
    torch.testing.assert_close(paired, pair_goals(batch.goal, None, len(LAYOUT.propositions)))


def test_training_on_pairs_takes_a_step_on_every_network() -> None:
    agent = _agent(0.5)
    before = [p.clone() for p in (*agent.actor.parameters(), *agent.critic.parameters())]
    losses = agent.update(_batch([1.0, 0.0, -1.0, 0.9] * 8, [True, False, True, True] * 8))
    after = list((*agent.actor.parameters(), *agent.critic.parameters()))
    assert set(losses) == set(agent.loss_names) and all(np.isfinite(v) for v in losses.values())
    assert sum(not torch.equal(a, b) for a, b in zip(before, after, strict=True)) == len(before)
