"""Pseudo-lidar, labels and observation layout against hand-computed values (spec §3, §4)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlx.envs.registry  # noqa: F401  (registers the ids)
from ltlx.envs.zones.params import variant_params
from ltlx.envs.zones.sensors import zone_readings

P = variant_params("ltl2action")
D = variant_params("deepltl")
E1 = math.exp(-1.0)
DELTA = 2 * math.pi / 16
FAR = [[-5.0, 5.0], [-5.0, -5.0]]  # behind-left and behind-right (bins 6 and 10), reading exp(-7.07) ≈ 0.001


def _zones(**colours: list[list[float]]) -> np.ndarray:
    """(1, 8, 2) zone array in label order J, R, W, Y with unspecified colours far away."""
    return np.array([[c for p in P.propositions for c in colours.get(p, FAR)]], dtype=float)


def _reference_lidar(robot_xy, yaw, centres, gain, bins=16):
    """Scalar transcription of safety-gym's obs_lidar_pseudo (spec §3.2), for one lidar."""
    obs = np.zeros(bins)
    size = 2 * math.pi / bins
    for p in centres:
        dx, dy = p[0] - robot_xy[0], p[1] - robot_xy[1]
        ego = complex(math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy)
        dist = abs(ego)
        angle = math.atan2(ego.imag, ego.real) % (2 * math.pi)
        if angle >= 2 * math.pi:  # rounding of a tiny negative angle; the original would index bin 16
            angle = 0.0
        b = int(angle / size)
        sensor = math.exp(-gain * dist)
        obs[b] = max(obs[b], sensor)
        alias = (angle - b * size) / size
        obs[(b + 1) % bins] = max(obs[(b + 1) % bins], alias * sensor)
        obs[(b - 1) % bins] = max(obs[(b - 1) % bins], (1 - alias) * sensor)
    return obs


def test_zone_straight_ahead_aliases_into_last_bin():
    """θ = 0: bin 0 and, across the 0/2π boundary, bin 15 read e^-1; bin 1 reads 0·e^-1."""
    lidar, _ = zone_readings(np.zeros((1, 2)), np.zeros(1), _zones(J=[[1.0, 0.0], [-5.0, 5.0]]), P)
    j = lidar[0, 0]
    assert j[0] == pytest.approx(E1)
    assert j[15] == pytest.approx(E1)
    assert j[1] == pytest.approx(0.0)
    assert np.count_nonzero(j > 0.01) == 2


def test_zone_just_below_two_pi_wraps_next_bin_to_zero():
    """θ = 2π − 0.1 lies in bin 15; its next bin is bin 0 (α·s) and its previous bin 14 ((1−α)·s)."""
    theta = 2 * math.pi - 0.1
    lidar, _ = zone_readings(
        np.zeros((1, 2)), np.zeros(1), _zones(R=[[2 * math.cos(theta), 2 * math.sin(theta)], [-5.0, 5.0]]), P
    )
    r = lidar[0, 1]
    s = math.exp(-2.0)
    alpha = (theta - 15 * DELTA) / DELTA
    assert r[15] == pytest.approx(s)
    assert r[0] == pytest.approx(alpha * s)
    assert r[14] == pytest.approx((1 - alpha) * s)


def test_ego_frame_rotation_and_left_is_positive_angle():
    """Robot facing +y (yaw π/2): a zone at world (0, 1) is ahead (bin 0); one at world (−1, 0) is left (θ = π/2, bin 4)."""
    lidar, _ = zone_readings(np.zeros((1, 2)), np.array([math.pi / 2]), _zones(W=[[0.0, 1.0], [-1.0, 0.0]]), P)
    w = lidar[0, 2]
    assert w[0] == pytest.approx(E1)
    assert w[4] == pytest.approx(E1)  # exactly on the bin start: α = 0
    assert w[3] == pytest.approx(E1)  # previous bin gets (1 − 0)·s
    assert w[5] == pytest.approx(0.0, abs=1e-12)


def test_bin_takes_max_over_zones_and_gain_half_for_deepltl():
    # Two yellow zones in the same bin (θ = 0.1 and 0.2 rad): the nearer one wins bin 0.
    near, far = [1.0 * math.cos(0.1), 1.0 * math.sin(0.1)], [2.0 * math.cos(0.2), 2.0 * math.sin(0.2)]
    lidar, _ = zone_readings(np.zeros((1, 2)), np.zeros(1), _zones(Y=[far, near]), P)
    assert lidar[0, 3, 0] == pytest.approx(E1)
    zones = np.array([[[1.0, 0.0], [-5.0, 5.0]] + [[5.0, -5.0]] * 6])  # blue first in DeepLTL's order
    lidar_d, _ = zone_readings(np.zeros((1, 2)), np.zeros(1), zones, D)
    assert lidar_d[0, 0, 0] == pytest.approx(math.exp(-0.5))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-2.5, 2.5), min_size=18, max_size=18),
    st.floats(-10, 10),
)
def test_vectorised_lidar_matches_scalar_reference(coords, yaw):
    robot = np.array([coords[:2]])
    zones = np.array(coords[2:]).reshape(1, 8, 2)
    lidar, _ = zone_readings(robot, np.array([yaw]), zones, P)
    for k in range(4):
        ref = _reference_lidar(robot[0], yaw, zones[0, 2 * k : 2 * k + 2], gain=1.0)
        np.testing.assert_allclose(lidar[0, k], ref, rtol=1e-12, atol=1e-12)


def test_labels_use_distance_to_centre_within_radius():
    centres = _zones(R=[[1.0, 0.0], [-5.0, 5.0]])
    _, inside = zone_readings(np.array([[1.24, 0.0]]), np.zeros(1), centres, P)
    _, outside = zone_readings(np.array([[1.26, 0.0]]), np.zeros(1), centres, P)
    assert inside[0].tolist() == [False, True, False, False]
    assert not outside.any()


def test_observation_order_and_size_through_the_env():
    env = gym.make("ltlx/Zones-v0").unwrapped
    layout = {
        "robot_pos": [0.0, 0.0],
        "robot_yaw": 0.0,
        "zones": {"J": [[1.0, 0.0], [-1.9, 1.9]], "R": [[0.0, 1.5], [-1.9, -1.9]], "W": [[-1.0, 0.0], [1.9, 1.9]], "Y": [[0.0, -2.0], [1.9, -1.9]]},
    }
    obs, info = env.reset(options=layout)
    assert obs.shape == (76,) and env.observation_space.shape == (76,)
    assert info["label"] == ()
    np.testing.assert_allclose(obs[0:3], [0.0, 0.0, 9.81], atol=1e-6)  # accelerometer: gravity only
    np.testing.assert_allclose(obs[3:6], 0.0, atol=1e-9)  # gyro at rest
    np.testing.assert_allclose(obs[6:9], [0.0, -0.5, 0.0], atol=1e-9)  # magnetometer, facing +x
    np.testing.assert_allclose(obs[9:12], 0.0, atol=1e-9)  # velocimeter at rest
    j, r, w, y = (obs[12 + 16 * k : 28 + 16 * k] for k in range(4))
    assert j[0] == pytest.approx(E1)  # J straight ahead at 1 m
    assert r[4] == pytest.approx(math.exp(-1.5))  # R to the left (θ = π/2 → bin 4)
    assert w[8] == pytest.approx(E1)  # W behind (θ = π → bin 8)
    assert y[12] == pytest.approx(math.exp(-2.0))  # Y to the right (θ = 3π/2 → bin 12)


def test_deepltl_observation_has_wall_sensor_last():
    env = gym.make("ltlx/ZonesDeepLTL-v0").unwrapped
    obs, _ = env.reset(seed=0, options={"robot_pos": [1.0, -2.0]})
    assert obs.shape == (80,)
    expected = np.exp(-np.abs([1.0 - 3.3, 1.0 + 3.3, -2.0 - 3.3, -2.0 + 3.3]))
    np.testing.assert_allclose(obs[76:], expected)
    assert env.propositions == ("blue", "green", "magenta", "yellow")
