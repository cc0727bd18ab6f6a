"""ZoneVectorEnv: make_vec wiring, equality with single envs step for step, the three autoreset modes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import ltlx.envs.registry  # noqa: F401  (registers the ids)
from ltlx.envs.zones.vector import ZoneVectorEnv

N = 4
HORIZON = 30  # short episodes so that autoreset happens several times in a test


def _actions(steps: int, n: int = N, seed: int = 0) -> np.ndarray:
    # Full thrust with random turning drives robots through zones and, in DeepLTL's variant, off the edge.
    rng = np.random.default_rng(seed)
    acts = rng.uniform(-1, 1, (steps, n, 2))
    acts[..., 0] = np.abs(acts[..., 0])
    return acts.astype(np.float32)


def _singles(env_id: str, seed: int, n: int = N, horizon: int = HORIZON):
    envs = [gym.make(env_id, max_episode_steps=horizon) for _ in range(n)]
    firsts = [env.reset(seed=seed + i) for i, env in enumerate(envs)]
    return envs, firsts


def test_make_vec_returns_the_batched_env_with_time_limit_from_registry():
    venv = gym.make_vec("ltlx/Zones-v0", num_envs=3)
    assert isinstance(venv, ZoneVectorEnv)
    assert venv.max_episode_steps == 1000
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 76) and venv.observation_space.shape == (3, 76)
    assert info["label"].shape == (3, 4) and info["label"].dtype == np.bool_
    assert venv.propositions == ("J", "R", "W", "Y")


@pytest.mark.parametrize("env_id", ["ltlx/Zones-v0", "ltlx/ZonesDeepLTL-v0"])
def test_next_step_matches_single_envs_step_for_step(env_id):
    steps, horizon = 450, 150  # 3 s episodes: long enough to reach zones and, for DeepLTL, the edge
    venv = gym.make_vec(env_id, num_envs=N, max_episode_steps=horizon)
    obs, info = venv.reset(seed=10)
    singles, firsts = _singles(env_id, 10, horizon=horizon)
    np.testing.assert_array_equal(obs, np.stack([o for o, _ in firsts]))
    done = np.zeros(N, dtype=bool)
    terminations = 0
    saw_label = False
    for acts in _actions(steps):
        obs, rew, term, trunc, info = venv.step(acts)
        for i, env in enumerate(singles):
            if done[i]:
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, inf = env.step(acts[i])
            np.testing.assert_array_equal(obs[i], o)
            assert (rew[i], term[i], trunc[i]) == (r, te, tr)
            label_row = tuple(p for p, on in zip(venv.propositions, info["label"][i], strict=True) if on)
            assert label_row == inf["label"]
            saw_label |= bool(inf["label"])
            done[i] = te or tr
            terminations += te
    assert saw_label, "the test should cover steps inside zones"
    if env_id == "ltlx/ZonesDeepLTL-v0":
        assert terminations > 0, "the test should cover out-of-bounds terminations"


def test_same_step_returns_reset_obs_and_final_obs():
    venv = ZoneVectorEnv(N, max_episode_steps=HORIZON, autoreset_mode="SameStep")
    venv.reset(seed=3)
    singles, _ = _singles("ltlx/Zones-v0", 3)
    for t, acts in enumerate(_actions(2 * HORIZON)):
        obs, _, _, trunc, info = venv.step(acts)
        for i, env in enumerate(singles):
            o, _, _, tr, inf = env.step(acts[i])
            assert trunc[i] == tr
            if tr:
                assert info["_final_obs"][i]
                np.testing.assert_array_equal(info["final_obs"][i], o)
                assert tuple(p for p, on in zip(venv.propositions, info["final_info"]["label"][i], strict=True) if on) == inf["label"]
                o, _ = env.reset()
            np.testing.assert_array_equal(obs[i], o)
        assert trunc.all() == ((t + 1) % HORIZON == 0)


def test_disabled_autoreset_needs_masked_reset():
    venv = ZoneVectorEnv(2, max_episode_steps=3, autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0)
    layout_1 = venv.layout(1)
    zero = np.zeros((2, 2), dtype=np.float32)
    for _ in range(3):
        _, _, _, trunc, _ = venv.step(zero)
    assert trunc.all()
    with pytest.raises(RuntimeError, match="reset_mask"):
        venv.step(zero)
    venv.reset(options={"reset_mask": np.array([True, False])})
    with pytest.raises(RuntimeError):  # sub-env 1 still has not been reset
        venv.step(zero)
    venv.reset(options={"reset_mask": np.array([False, True])})
    assert venv.layout(1) != layout_1  # a new episode, drawn from sub-env 1's own generator
    venv.step(zero)


def test_reset_with_seed_list_and_per_env_layouts():
    venv = ZoneVectorEnv(3)
    venv.reset(seed=[5, None, 7])
    single = gym.make("ltlx/Zones-v0")
    single.reset(seed=7)
    assert venv.layout(2) == single.unwrapped.layout()
    fixed = single.unwrapped.layout()
    obs, _ = venv.reset(options={"layouts": [None, fixed, {"robot_pos": [0.0, 0.0]}]})
    assert venv.layout(1) == fixed
    assert venv.layout(2)["robot_pos"] == [0.0, 0.0]
    np.testing.assert_array_equal(obs[1], single.reset(options=fixed)[0])
    with pytest.raises(ValueError, match="unknown reset options"):
        venv.reset(options={"robot": [0, 0]})
