"""Both learners implement `Learner`: values, features and specs equal explicit network computations."""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np
import pytest
import torch

from ltlx.agents.build import build_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import DQNAgent, make_dqn
from ltlx.agents.protocol import Learner
from ltlx.agents.sac import SACAgent, make_sac

OBS_DIM, GOAL_DIM, ACTION_DIM, NUM_ACTIONS, ROWS = 6, 4, 2, 3, 9


def _sac() -> SACAgent:
    torch.manual_seed(0)
    return make_sac(OBS_DIM, GOAL_DIM, ACTION_DIM, SACConfig(hidden=(16, 8)), obs_scale=[0.5] * OBS_DIM)


def _dqn(encoder: str = "flat") -> DQNAgent:
    torch.manual_seed(0)
    shape = (OBS_DIM,) if encoder == "flat" else (8, 8, 3)
    return make_dqn(shape, GOAL_DIM, NUM_ACTIONS, DQNConfig(hidden=(16,), encoder=encoder))


def _inputs(obs_shape: tuple[int, ...], uint8: bool = False) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    obs = rng.integers(0, 256, (ROWS, *obs_shape), dtype=np.uint8) if uint8 else rng.normal(size=(ROWS, *obs_shape)).astype(np.float32)
    goals = (rng.random((ROWS, GOAL_DIM)) < 0.5).astype(np.float32)
    return obs, goals


@pytest.mark.parametrize("make", [_sac, _dqn], ids=["sac", "dqn"])
def test_agents_have_every_member_of_the_protocol(make: Any) -> None:
    agent = make()
    members = {name for name, _ in inspect.getmembers(Learner) if not name.startswith("_")} | set(Learner.__annotations__)
    assert members >= {"act", "forget", "update", "value", "action_value", "frozen_features", "spec", "state_dict", "load_state_dict", "device",
                       "loss_names"}  # fmt: skip
    for name in members:
        assert hasattr(agent, name), name
    assert isinstance(agent.device, torch.device) and all(isinstance(n, str) for n in agent.loss_names)


def test_sac_values_are_twin_critic_minimum_at_the_mean_action() -> None:
    agent = _sac()
    obs, goals = _inputs((OBS_DIM,))
    actions = np.random.default_rng(2).uniform(-1, 1, (ROWS, ACTION_DIM)).astype(np.float32)
    o, g, a = torch.from_numpy(obs), torch.from_numpy(goals), torch.from_numpy(actions)
    with torch.no_grad():
        x = torch.cat([o * 0.5, g], dim=-1)  # the actor's input: scaled observation ⊕ goal
        h = torch.relu(agent.actor.body(x))
        mean_action = torch.tanh(agent.actor.mean(h))

        def twin_min(act: torch.Tensor) -> np.ndarray:
            xa = torch.cat([o * 0.5, g, act], dim=-1)
            return torch.minimum(agent.critic.q1(xa), agent.critic.q2(xa)).squeeze(-1).numpy()

        expected_v, expected_q = twin_min(mean_action), twin_min(a)
        body = agent.critic.q1[:-1]
        expected_features = body(torch.cat([o * 0.5, torch.zeros(ROWS, GOAL_DIM + ACTION_DIM)], dim=-1)).numpy()
    np.testing.assert_array_equal(agent.value(obs, goals), expected_v)
    np.testing.assert_array_equal(agent.action_value(obs, goals, actions), expected_q)
    features = agent.frozen_features()
    with torch.no_grad():
        np.testing.assert_array_equal(features(o).numpy(), expected_features)
    assert not any(p.requires_grad for p in features.parameters())


@pytest.mark.parametrize("encoder", ["flat", "cnn"])
def test_dqn_values_are_the_q_network_max_and_gather(encoder: str) -> None:
    agent = _dqn(encoder)
    obs, goals = _inputs(agent.obs_shape, uint8=encoder == "cnn")
    actions = np.random.default_rng(3).integers(0, NUM_ACTIONS, ROWS)
    o, g = torch.from_numpy(obs), torch.from_numpy(goals)
    with torch.no_grad():
        z = agent.q_net.encoder(o)
        q = agent.q_net.head(torch.cat([z, g], dim=-1))
        expected_features = agent.q_net.head[:-1](torch.cat([z, torch.zeros(ROWS, GOAL_DIM)], dim=-1)).numpy()
    np.testing.assert_array_equal(agent.value(obs, goals), q.max(dim=-1).values.numpy())
    np.testing.assert_array_equal(agent.action_value(obs, goals, actions), q.numpy()[np.arange(ROWS), actions])
    with torch.no_grad():
        np.testing.assert_array_equal(agent.frozen_features()(o).numpy(), expected_features)


def test_frozen_features_do_not_follow_later_training() -> None:
    agent = _dqn()
    obs, _ = _inputs((OBS_DIM,))
    features = agent.frozen_features()
    with torch.no_grad():
        before = features(torch.from_numpy(obs)).numpy()
        for p in agent.q_net.parameters():
            p.add_(1.0)
        np.testing.assert_array_equal(features(torch.from_numpy(obs)).numpy(), before)


@pytest.mark.parametrize("make", [_sac, _dqn, lambda: _dqn("cnn")], ids=["sac", "dqn", "dqn-cnn"])
def test_a_learner_rebuilt_from_its_spec_computes_the_same_values(make: Any) -> None:
    agent = make()
    spec = agent.spec()
    assert spec["goal_dim"] == GOAL_DIM and all(isinstance(x, int) for x in spec["obs_shape"])
    twin = build_learner(spec)
    twin.load_state_dict(agent.state_dict())
    assert twin.spec() == spec
    obs, goals = _inputs(tuple(spec["obs_shape"]), uint8=spec["config"]["encoder"] == "cnn" if spec["algo"] == "dqn" else False)
    np.testing.assert_array_equal(twin.value(obs, goals), agent.value(obs, goals))


def test_specs_in_the_policy_file_format_written_so_far_still_build() -> None:
    """Spec dicts written out literally, as `policy.pt` files on disk hold them."""
    sac_spec = {"algo": "sac", "obs_shape": [OBS_DIM], "goal_dim": GOAL_DIM, "action_dim": ACTION_DIM,
                "config": {"gamma": 0.98, "tau": 0.005, "actor_lr": 3e-4, "critic_lr": 3e-4, "alpha_lr": 3e-4,
                           "init_alpha": 0.1, "autotune_alpha": True, "target_entropy_per_dim": -1.0,
                           "backup_entropy": False, "hidden": [16, 8]}}  # fmt: skip
    dqn_spec = {"algo": "dqn", "obs_shape": [8, 8, 3], "goal_dim": GOAL_DIM, "num_actions": NUM_ACTIONS,
                "config": {"gamma": 0.98, "lr": 5e-4, "tau": 1.0, "target_update_interval": 250, "eps_start": 1.0,
                           "eps_end": 0.05, "eps_decay_steps": 10_000, "max_grad_norm": 10.0, "value_bounds": [-1.0, 1.0],
                           "hidden": [16], "encoder": "cnn"}}  # fmt: skip
    sac, dqn = build_learner(sac_spec), build_learner(dqn_spec)
    assert isinstance(sac, SACAgent) and sac.config.hidden == (16, 8) and not sac.config.backup_entropy
    defaults = {"distance_inputs": "raw", "action_range": "full", "goal_inputs": "flat", "role_width": 32, "next_goal_share": 0.0, "next_goal_weight": 1.0}
    assert sac.spec() == {**sac_spec, "config": {**sac_spec["config"], **defaults}}
    assert isinstance(dqn, DQNAgent) and dqn.config.value_bounds == (-1.0, 1.0)
    # options added since then take their defaults, which reproduce the networks those files hold
    assert dqn.spec() == {**dqn_spec, "config": {**dqn_spec["config"], "cnn_patch": 0, "eps_per_goal": False, "eps_goal_clock": "goal",
                                          "self_loop_guard": False, "loop_guard": False, "random_action_floor": None, "goal_inputs": "flat",
                                          "role_width": 32, "act_average": 0.0}}
    with pytest.raises(ValueError, match="unknown learner"):
        build_learner({**dqn_spec, "algo": "ppo"})
