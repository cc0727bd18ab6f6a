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
