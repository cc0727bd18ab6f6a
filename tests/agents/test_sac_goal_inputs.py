"""SAC's `goal_inputs: propositions`: each proposition's sensor block read through the role the goal
gives it (`PropositionRoles`): the same networks for every renaming of the propositions, rebuilt
from the learner's spec, with the frozen features LSPI fits on, and rejected where it cannot work."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from ltlx.agents.build import LearnerMismatch, build_learner, make_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.networks import PropositionRoles
from ltlx.agents.sac import make_sac
from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

INFO = ENVS["zones"]
LAYOUT = GoalLayout(INFO.propositions, GoalSpace.FULL)
OBS_DIM = 76


def _agent(seed: int = 0, **config: object):  # type: ignore[no-untyped-def]
    torch.manual_seed(seed)
    cfg = SACConfig(goal_inputs="propositions", **config)  # type: ignore[arg-type]
    spans = INFO.distance_spans(OBS_DIM) if cfg.distance_inputs != "raw" else None
    return make_sac(OBS_DIM, LAYOUT.dim, 2, cfg, obs_scale=INFO.observation_scale(OBS_DIM), distance_spans=spans,
                    proposition_inputs=INFO.proposition_inputs)  # fmt: skip


def _renamed(obs: np.ndarray, goals: np.ndarray, order: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The same situations with the propositions renamed: proposition k's lidar and goal entries
    become those of proposition order[k]."""
    out = obs.copy()
    for k, src in enumerate(order):
        (a, b), (c, d) = INFO.proposition_inputs[k], INFO.proposition_inputs[src]
        out[:, a:b] = obs[:, c:d]
    types = len(LAYOUT.types)
    return out, goals.reshape(len(goals), -1, types)[:, order].reshape(len(goals), -1)


def test_the_lidar_blocks_are_each_colour_s_sixteen_bins_in_proposition_order() -> None:
    assert INFO.proposition_inputs == ((12, 28), (28, 44), (44, 60), (60, 76))
    assert ENVS["zones-deepltl"].proposition_inputs == INFO.proposition_inputs
    assert ENVS["minigrid"].proposition_inputs == ()


@pytest.mark.parametrize("coding", ["raw", "sqrt"])
def test_renaming_the_propositions_changes_no_value_and_no_action(coding: str) -> None:
    agent = _agent(distance_inputs=coding)
    rng = np.random.default_rng(0)
    obs = rng.uniform(0, 1, (32, OBS_DIM)).astype(np.float32)
    goals = LAYOUT.encode_many([Goal.of(reach={"W": True, "J": False}, maintain={"Y": False}), Goal.of(reach={"R": True})] * 16)
    order = [2, 3, 1, 0]  # J <- W, R <- Y, W <- R, Y <- J
    obs2, goals2 = _renamed(obs, goals, order)
    assert not np.array_equal(goals, goals2)
    np.testing.assert_allclose(agent.value(obs2, goals2), agent.value(obs, goals), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(agent.act(obs2, goals2, explore=False, step=0), agent.act(obs, goals, explore=False, step=0), rtol=1e-5, atol=1e-6)
    # ... while the flat networks tell the colours apart
    torch.manual_seed(0)
    flat = make_sac(OBS_DIM, LAYOUT.dim, 2, SACConfig(), obs_scale=INFO.observation_scale(OBS_DIM))
    assert not np.allclose(flat.value(obs2, goals2), flat.value(obs, goals), atol=1e-4)


def test_the_role_of_a_zone_changes_what_the_networks_see() -> None:
    """The same observation under reach(R) and under reach(R) ∧ maintain(!Y): different inputs."""
    roles = _agent().critic.roles
    assert isinstance(roles, PropositionRoles)
    z = torch.as_tensor(np.random.default_rng(1).uniform(0, 1, (1, OBS_DIM)).astype(np.float32))
    plain = roles(z, torch.as_tensor(LAYOUT.encode(Goal.of(reach={"R": True}))[None]))
    avoid = roles(z, torch.as_tensor(LAYOUT.encode(Goal.of(reach={"R": True}, maintain={"Y": False}))[None]))
    assert plain.shape == (1, roles.out_dim) and not torch.allclose(plain, avoid)
    # the features outside every block (the robot's own sensors) pass through unchanged
    torch.testing.assert_close(plain[:, :12], z[:, :12])


def test_the_learner_is_rebuilt_from_its_spec_and_gives_lspi_goal_dependent_features() -> None:
    agent = _agent(distance_inputs="sqrt")
    spec = agent.spec()
    assert spec["proposition_inputs"] == [list(b) for b in INFO.proposition_inputs] and spec["config"]["goal_inputs"] == "propositions"
    rebuilt = build_learner(spec)
    rebuilt.load_state_dict(agent.state_dict())
    rng = np.random.default_rng(2)
    obs = rng.uniform(0, 1, (6, OBS_DIM)).astype(np.float32)
    goals = LAYOUT.encode_many([Goal.of(reach={"J": True}, maintain={"R": False})] * 6)
    np.testing.assert_array_equal(rebuilt.value(obs, goals), agent.value(obs, goals))
    frozen = agent.frozen_features()
    o = torch.as_tensor(obs)
    with_goal, without = frozen(o, torch.as_tensor(goals[0])), frozen(o)
    assert with_goal.shape == without.shape == (6, agent.config.hidden[-1]) and not torch.allclose(with_goal, without)
    # ψ is frozen: training the learner further leaves it as it was
    before = with_goal.clone()
    with torch.no_grad():
        for p in agent.critic.parameters():
            p.add_(0.1)
    torch.testing.assert_close(frozen(o, torch.as_tensor(goals[0])), before)


def test_settings_that_cannot_work_are_refused() -> None:
    with pytest.raises(ValueError, match="goal_inputs must be one of"):
        SACConfig(goal_inputs="sets")
    with pytest.raises(ValueError, match="distance_inputs 'both'"):
        SACConfig(goal_inputs="propositions", distance_inputs="both")
    box = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    obs_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
    with pytest.raises(LearnerMismatch, match="no sensor block per proposition"):
        make_learner("sac", obs_space, box, LAYOUT.dim, sac=SACConfig(goal_inputs="propositions"), dqn=DQNConfig(), env_name="toy")
    with pytest.raises(ValueError, match="equally wide"):
        PropositionRoles([(0, 4), (4, 6)], 8, 4)
    with pytest.raises(ValueError, match="does not split"):
        PropositionRoles([(0, 4), (4, 8)], 8, 3)


def test_blocks_given_in_any_order_read_the_same_features_as_adjacent_ones() -> None:
    """The slice path (adjacent blocks in order) and the index path (any blocks) compute the same layer."""
    torch.manual_seed(0)
    adjacent = PropositionRoles([(2, 5), (5, 8)], 10, 4, width=4)
    torch.manual_seed(0)
    scattered = PropositionRoles([(2, 5), (7, 10)], 10, 4, width=4)
    z = torch.rand(3, 10)
    goal = torch.tensor([[1.0, 0, 0, 1], [0, 1, 0, 0], [0, 0, 0, 0]])
    moved = torch.cat([z[:, :5], z[:, 8:10], z[:, 5:8]], dim=1)  # the second block moved to 7..10
    out_a, out_s = adjacent(z, goal), scattered(moved, goal)
    # the same embeddings, and the same features outside the blocks (z's 0, 1, 8 and 9 in both)
    torch.testing.assert_close(out_a, out_s)
