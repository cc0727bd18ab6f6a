"""SAC's `action_range: responsive`: the actor's commands span each actuator's responsive range
(ZoneEnv's thrust saturates at |a0| = 0.05), the critic reads them on the actor's scale, and both
survive a rebuild from the learner's spec; LSPI bins the commands on the same scale."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from ltlx.agents.build import LearnerMismatch, build_learner, make_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.sac import make_sac
from ltlx.envs.catalog import ENVS

SPANS = ENVS["zones"].action_spans


def _pair() -> tuple:
    torch.manual_seed(0)
    responsive = make_sac(76, 8, 2, SACConfig(action_range="responsive"), action_spans=SPANS)
    torch.manual_seed(0)
    full = make_sac(76, 8, 2, SACConfig())
    return responsive, full


def test_the_point_robot_s_thrust_is_the_saturating_dimension() -> None:
    assert SPANS == (0.05, 1.0) and ENVS["zones-deepltl"].action_spans == SPANS
    assert ENVS["toy-continuous"].action_spans == ()


def test_the_actor_s_commands_are_its_full_range_commands_scaled_to_the_spans() -> None:
    responsive, full = _pair()  # the same weights
    rng = np.random.default_rng(0)
    obs, goal = rng.uniform(0, 1, (64, 76)).astype(np.float32), np.zeros((64, 8), np.float32)
    eps = rng.standard_normal((64, 2)).astype(np.float32)
    for explore in (False, True):
        a = responsive.act(obs, goal, explore=explore, step=0, noise=eps)
        b = full.act(obs, goal, explore=explore, step=0, noise=eps)
        np.testing.assert_allclose(a, b * np.asarray(SPANS, np.float32), rtol=1e-6, atol=1e-8)
        assert np.abs(a[:, 0]).max() <= 0.05 + 1e-7 and np.abs(a[:, 1]).max() > 0.05
    # log-density of the scaled command: the full-range one's, less log of the scale's volume
    o, g, e = (torch.as_tensor(x) for x in (obs, goal, eps))
    _, logp_r = responsive.actor(o, g, eps=e)
    _, logp_f = full.actor(o, g, eps=e)
    torch.testing.assert_close(logp_r, logp_f - float(np.log(SPANS).sum()))
    # the critic reads a command on the actor's scale: Q(s, g, span · a) = Q_full(s, g, a)
    a = full.act(obs, goal, explore=True, step=0, noise=eps)
    np.testing.assert_allclose(responsive.action_value(obs, goal, a * np.asarray(SPANS, np.float32)), full.action_value(obs, goal, a), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(responsive.value(obs, goal), full.value(obs, goal), rtol=1e-5, atol=1e-6)


def test_the_range_is_rebuilt_from_the_spec_and_full_range_weights_load_as_before() -> None:
    responsive, full = _pair()
    obs, goal = np.random.default_rng(1).uniform(0, 1, (5, 76)).astype(np.float32), np.zeros((5, 8), np.float32)
    assert responsive.spec()["action_scale"] == pytest.approx(list(SPANS)) and "action_scale" not in full.spec()
    rebuilt = build_learner(responsive.spec())
    rebuilt.load_state_dict(responsive.state_dict())
    np.testing.assert_array_equal(rebuilt.act(obs, goal, explore=False, step=0), responsive.act(obs, goal, explore=False, step=0))
    assert "actor.action_scale" not in responsive.state_dict()["actor"]  # weights files keep their keys
    plain = build_learner(full.spec())
    plain.load_state_dict(full.state_dict())
    np.testing.assert_array_equal(plain.act(obs, goal, explore=False, step=0), full.act(obs, goal, explore=False, step=0))


def test_an_env_without_actuator_ranges_is_refused() -> None:
    box = gym.spaces.Box(-1.0, 1.0, (2,))
    sac = SACConfig(action_range="responsive")
    with pytest.raises(LearnerMismatch, match="names no actuator ranges"):
        make_learner("sac", gym.spaces.Box(-1.0, 1.0, (4,)), box, 8, sac=sac, dqn=DQNConfig(), env_name="toy-continuous")
    with pytest.raises(ValueError, match="full, responsive"):
        SACConfig(action_range="half")


def test_lspi_bins_the_commands_on_the_actor_s_scale() -> None:
    from ltlx.explorer.explorer import ActionSpec

    commands = np.array([[0.05, -1.0], [-0.05, 1.0], [0.0, 0.0]], dtype=np.float32)
    # Binned as given, every thrust command falls in the middle of 3 bins; on the actor's scale they spread.
    plain, n = ActionSpec(box_dim=2).indices(commands, 3)
    scaled, m = ActionSpec(box_dim=2, scale=SPANS).indices(commands, 3)
    assert n == m == 9 and list(plain // 3) == [1, 1, 1] and list(scaled // 3) == [2, 0, 1]
    assert list(scaled % 3) == list(plain % 3) == [0, 2, 1]
    assert ActionSpec(num_actions=7).indices(np.array([3, 6]), 3)[0].tolist() == [3, 6]


def test_the_explorer_reads_the_binning_scale_off_the_learner() -> None:
    from ltlx.explorer.explorer import ActionSpec

    responsive, full = _pair()
    binned = ActionSpec.of_learner(responsive.spec())
    assert binned.box_dim == 2 and binned.scale == pytest.approx(SPANS)  # float32 in the networks
    assert ActionSpec.of_learner(full.spec()) == ActionSpec(box_dim=2)
    assert ActionSpec.of_learner({"action_dim": 7}, num_actions=7) == ActionSpec(num_actions=7)
