"""`env.kwargs.history`: the last k distinct observations, newest first (`ltlx.envs.history`)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ltlx.envs.registry  # noqa: F401  (registers the ids)
from ltlx.config.strict import ConfigError
from ltlx.config.registry import check_env_kwargs
from ltlx.config.schema import EnvConfig
from ltlx.envs.catalog import ENVS
from ltlx.envs.history import DistinctHistory, history_length
from ltlx.envs.minigrid import Action
from ltlx.envs.vector import make_vector_env

MINIGRID = ENVS["minigrid"].gym_id


def _pair(observation: str) -> tuple[gym.Env, DistinctHistory]:
    kwargs = {"observation": observation, "layout": "reference"}
    return gym.make(MINIGRID, **kwargs), DistinctHistory(gym.make(MINIGRID, **kwargs), 3)


def test_views_are_newest_first_and_a_step_that_changes_nothing_adds_none() -> None:
    # The reference layout starts at (2, 3) facing the locked red door two cells away: the first
    # FORWARD moves, the second bumps into the door and leaves the view as it was.
    plain, wrapped = _pair("symbolic")
    first, _ = plain.reset(seed=0)
    stacked, _ = wrapped.reset(seed=0)
    assert stacked.shape == (7, 7, 9) and wrapped.observation_space.shape == (7, 7, 9)
    assert all(np.array_equal(stacked[..., 3 * k : 3 * k + 3], first) for k in range(3))  # nothing came before
    views = [first]
    for action in (Action.FORWARD, Action.FORWARD, Action.TURN_LEFT, Action.TURN_LEFT):
        obs, *_ = plain.step(action)
        before = stacked
        stacked, *_ = wrapped.step(action)
        if np.array_equal(obs, views[-1]):
            assert np.array_equal(stacked, before)  # the bump: an unchanged view stays an unchanged observation
        else:
            views.append(obs)
        expected = [views[max(len(views) - 1 - k, 0)] for k in range(3)]
        assert np.array_equal(stacked, np.concatenate(expected, axis=-1))
    assert len(views) == 4  # forward, (bump), left, left: three changes after the first view


def test_flat_blocks_keep_their_offsets_and_bounds_tile() -> None:
    plain, wrapped = _pair("roles")
    width = plain.observation_space.shape[0]
    assert wrapped.observation_space.shape == (3 * width,)
    assert np.array_equal(wrapped.observation_space.high, np.tile(plain.observation_space.high, 3))
    plain.reset(seed=1)
    wrapped.reset(seed=1)
    obs, *_ = plain.step(Action.TURN_RIGHT)
    stacked, *_ = wrapped.step(Action.TURN_RIGHT)
    # The current view sits where the env documents it, so per-proposition blocks still read it.
    assert np.array_equal(stacked[:width], obs) and wrapped.observation_space.contains(stacked)


def test_vector_envs_take_history_from_the_kwargs() -> None:
    plain, stacked = make_vector_env("minigrid", 2, {"observation": "roles"}), make_vector_env("minigrid", 2, {"observation": "roles", "history": 2})
    width = plain.single_observation_space.shape[0]
    assert stacked.single_observation_space.shape == (2 * width,)
    a, _ = plain.reset(seed=[5, 6])
    b, _ = stacked.reset(seed=[5, 6])
    np.testing.assert_array_equal(b[:, :width], a)
    a, *_ = plain.step(np.array([Action.TURN_LEFT, Action.TURN_RIGHT]))
    b2, *_ = stacked.step(np.array([Action.TURN_LEFT, Action.TURN_RIGHT]))
    np.testing.assert_array_equal(b2[:, :width], a)
    np.testing.assert_array_equal(b2[:, width:], b[:, :width])  # the previous view moved back one slot


def test_envs_whose_learners_rescale_features_by_position_refuse_history() -> None:
    # ZoneEnv's learners scale its accelerometer and decode its lidar by feature index, for one
    # observation's width: older views would be read raw.
    with pytest.raises(ValueError, match="zones's learners rescale its observation features by position"):
        make_vector_env("zones", 1, {"history": 2})
    with pytest.raises(ConfigError, match="history is for envs without"):
        check_env_kwargs(EnvConfig(name="zones", kwargs={"history": 3}), "experiments.x")


@pytest.mark.parametrize("value", [0, -2, 1.5, True, "four"])
def test_bad_history_values_are_refused(value: object) -> None:
    with pytest.raises(ValueError, match="history must be a positive int"):
        history_length({"history": value}, "minigrid")
    with pytest.raises(ConfigError, match="history must be a positive int"):
        check_env_kwargs(EnvConfig(name="minigrid", kwargs={"observation": "symbolic", "history": value}), "experiments.x")


def test_history_is_optional_and_popped() -> None:
    kwargs = {"observation": "symbolic", "history": 4}
    assert history_length(kwargs, "minigrid") == 4 and kwargs == {"observation": "symbolic"}
    assert history_length({}, "minigrid") == 1
    check_env_kwargs(EnvConfig(name="minigrid", kwargs={"observation": "symbolic", "history": 4}), "experiments.x")
    with pytest.raises(ValueError, match="int >= 2"):
        DistinctHistory(gym.make(MINIGRID, observation="symbolic"), 1)
