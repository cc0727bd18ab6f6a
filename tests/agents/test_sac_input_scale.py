"""The observation scale of SAC's networks (ZoneEnv's accelerometer), applied inside and checkpointed."""

import numpy as np
import torch

from ltlx.agents.config import SACConfig
from ltlx.agents.sac import make_sac


def test_zone_input_scale_is_applied_inside_the_networks_and_saved_with_the_weights():
    from ltlx.envs.catalog import ENVS

    scale = ENVS["zones"].observation_scale(76)
    assert scale is not None and scale[:3] == (0.1, 0.1, 0.1) and set(scale[3:]) == {1.0}
    assert ENVS["toy"].observation_scale(4) is None

    torch.manual_seed(0)
    scaled = make_sac(76, 8, 2, SACConfig(), obs_scale=scale)
    torch.manual_seed(0)
    plain = make_sac(76, 8, 2, SACConfig())
    obs = np.random.default_rng(0).standard_normal((5, 76)).astype(np.float32) * 10
    goal = np.zeros((5, 8), np.float32)
    # same weights: the scaled agent on raw obs acts as the plain one on pre-scaled obs
    np.testing.assert_allclose(
        scaled.act(obs, goal, explore=False, step=0), plain.act(obs * np.asarray(scale, np.float32), goal, explore=False, step=0), atol=1e-6
    )
    # a rebuilt agent (default scale) gets the scale back from the state dict
    rebuilt = make_sac(76, 8, 2, SACConfig())
    rebuilt.load_state_dict(scaled.state_dict())
    np.testing.assert_array_equal(rebuilt.act(obs, goal, explore=False, step=0), scaled.act(obs, goal, explore=False, step=0))


def test_distance_coded_inputs_are_fed_linear_in_the_distance():
    from ltlx.agents.networks import FlatEncoder
    from ltlx.envs.catalog import ENVS

    spans = ENVS["zones"].distance_spans(76)
    assert spans is not None and set(spans[:12]) == {0.0} and set(spans[12:]) == {7.0}  # the four lidars
    deepltl = ENVS["zones-deepltl"].distance_spans(80)
    assert deepltl is not None and set(deepltl[12:76]) == {3.5} and set(deepltl[76:]) == {7.0}  # gain 0.5; wall sensor
    assert ENVS["toy-continuous"].distance_spans(4) is None

    encoder = FlatEncoder((76,), ENVS["zones"].observation_scale(76), spans, "linear")
    obs = torch.zeros(1, 76)
    obs[0, 0], obs[0, 5] = 9.81, -0.4  # IMU: scaled as before, negative values kept
    obs[0, 12:16] = torch.exp(-torch.tensor([0.0, 0.5, 3.0, 7.0]))
    x = encoder(obs)[0]
    torch.testing.assert_close(x[12:16], torch.tensor([1.0, 1 - 0.5 / 7, 1 - 3.0 / 7, 0.0]))
    assert x[16] == 0.0  # an empty bin stays 0
    torch.testing.assert_close(x[[0, 5]], torch.tensor([0.981, -0.4]))
    # both: the raw observation (scaled), then the linear block, zero where nothing is distance-coded
    both = FlatEncoder((76,), ENVS["zones"].observation_scale(76), spans, "both")
    y = both(obs)[0]
    assert both.out_dim == y.shape[0] == 152
    torch.testing.assert_close(y[:76], obs[0] * torch.as_tensor(ENVS["zones"].observation_scale(76)))
    torch.testing.assert_close(y[76 + 12 : 76 + 16], x[12:16])
    assert set(y[76:88].tolist()) == {0.0}
    # sqrt: half the gain on the lidars, exp(-d/2); everything else as before
    root = FlatEncoder((76,), ENVS["zones"].observation_scale(76), spans, "sqrt")
    z = root(obs)[0]
    assert root.out_dim == z.shape[0] == 76
    torch.testing.assert_close(z[12:16], torch.exp(-torch.tensor([0.0, 0.5, 3.0, 7.0]) / 2))
    assert z[16] == 0.0
    torch.testing.assert_close(z[[0, 5]], torch.tensor([0.981, -0.4]))


def test_distance_inputs_are_an_agent_option_saved_with_the_weights_and_old_weights_load():
    import gymnasium as gym
    import pytest

    from ltlx.agents.build import LearnerMismatch, build_learner, make_learner
    from ltlx.agents.config import DQNConfig
    from ltlx.envs.catalog import ENVS

    spans = ENVS["zones"].distance_spans(76)
    torch.manual_seed(0)
    coded = make_sac(76, 8, 2, SACConfig(distance_inputs="both"), distance_spans=spans)
    torch.manual_seed(0)
    plain = make_sac(76, 8, 2, SACConfig(), distance_spans=spans)  # raw: the spans are ignored
    obs = np.random.default_rng(1).uniform(0.0, 1.0, (5, 76)).astype(np.float32)
    goal = np.zeros((5, 8), np.float32)
    assert not np.allclose(coded.act(obs, goal, explore=False, step=0), plain.act(obs, goal, explore=False, step=0))
    assert coded.spec()["obs_shape"] == [76] and coded.spec()["goal_dim"] == 8
    rebuilt = build_learner(coded.spec())
    rebuilt.load_state_dict(coded.state_dict())
    np.testing.assert_array_equal(rebuilt.act(obs, goal, explore=False, step=0), coded.act(obs, goal, explore=False, step=0))
    # weights saved before the option existed (no log_span buffer) load as raw inputs
    old = plain.state_dict()
    for net in ("actor", "critic", "critic_target"):
        del old[net]["encoder.log_span"]
    again = make_sac(76, 8, 2, SACConfig())
    again.load_state_dict(old)
    np.testing.assert_array_equal(again.act(obs, goal, explore=False, step=0), plain.act(obs, goal, explore=False, step=0))
    box = gym.spaces.Box(-1.0, 1.0, (2,))
    with pytest.raises(LearnerMismatch, match="no distance-coded inputs"):
        make_learner("sac", gym.spaces.Box(-1.0, 1.0, (4,)), box, 8, sac=SACConfig(distance_inputs="linear"), dqn=DQNConfig(), env_name="toy-continuous")
    with pytest.raises(ValueError, match="raw, sqrt, linear, both"):
        SACConfig(distance_inputs="log")
