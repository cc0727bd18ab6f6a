"""Pseudo-lidar, labels and DeepLTL's wall sensor for a batch of robots, in vectorised numpy.

All functions take a leading batch axis N, so the single env (N = 1) and the vector env run the
same arithmetic and produce identical numbers.

Pseudo-lidar (safety-gym `obs_lidar_pseudo`, spec §3.2): one 16-bin lidar per zone colour, no
ray casting. For each zone centre p of that colour, with the robot at q and yaw ψ:

    v = R(ψ)ᵀ (p − q)          ego-frame offset, x forward
    d = |v|,  θ = atan2(v_y, v_x) mod 2π,  b = ⌊θ / Δ⌋,  Δ = 2π / 16
    s = exp(−gain · d)
    o[b] ← max(o[b], s)
    α = (θ − bΔ) / Δ
    o[(b+1) mod 16] ← max(·, α s),   o[(b−1) mod 16] ← max(·, (1−α) s)

The neighbour weights are kept exactly as in the original (the previous bin gets (1−α)·s, which
is the larger share when θ is close to the *next* bin); matching the original matters more here
than symmetry, because learned policies and published numbers depend on it.

Worked example (gain 1): a zone 1 m straight ahead has θ = 0, b = 0, α = 0, so bin 0 reads
e⁻¹ ≈ 0.368, bin 15 (the previous bin, across the 0/2π boundary) reads (1−0)·e⁻¹ = 0.368 as
well, and bin 1 reads 0.
"""

from __future__ import annotations

import math

import numpy as np

from ltlx.envs.zones.params import ZoneParams

TWO_PI = 2.0 * math.pi


def zone_readings(
    robot_xy: np.ndarray, robot_yaw: np.ndarray, zone_xy: np.ndarray, params: ZoneParams
) -> tuple[np.ndarray, np.ndarray]:
    """Lidar readings and labels.

    Args:
        robot_xy: (N, 2) robot centres, world frame, metres.
        robot_yaw: (N,) yaw angles, radians (any range).
        zone_xy: (N, Z, 2) zone centres in label order (propositions sorted, `zones_per_colour` each).

    Returns:
        lidar: (N, P, B) readings in [0, 1], one row per proposition in `params.propositions` order.
        labels: (N, P) bool, True where the robot centre is within `zone_radius` of a zone of that
            colour (distance ≤ radius, as in LTL2Action's `get_events`).
    """
    n = robot_xy.shape[0]
    n_props, n_bins, per = len(params.propositions), params.lidar_bins, params.zones_per_colour
    rel = zone_xy - robot_xy[:, None, :]  # (N, Z, 2) world-frame offsets
    dist = np.hypot(rel[..., 0], rel[..., 1])  # (N, Z)
    labels = (dist <= params.zone_radius).reshape(n, n_props, per).any(axis=2)

    cos, sin = np.cos(robot_yaw)[:, None], np.sin(robot_yaw)[:, None]
    ego_x = cos * rel[..., 0] + sin * rel[..., 1]  # Rᵀ v: forward component
    ego_y = cos * rel[..., 1] - sin * rel[..., 0]  # left component
    theta = np.arctan2(ego_y, ego_x) % TWO_PI
    theta[theta >= TWO_PI] = 0.0  # x % 2π can round up to 2π for tiny negative x; that angle is 0
    bin_size = TWO_PI / n_bins
    scaled = theta / bin_size
    b = np.floor(scaled).astype(np.intp)  # (N, Z) in [0, B)
    alias = (theta - b * bin_size) / bin_size  # α ∈ [0, 1), computed as written in the original
    reading = np.exp(-params.lidar_gain * dist)

    # Scatter-max the three contributions of every zone into a flat (N·P·B) buffer.
    colour = np.repeat(np.arange(n_props), per)  # (Z,) lidar row of each zone slot
    row = (np.arange(n)[:, None] * n_props + colour[None, :]) * n_bins  # (N, Z) start of that lidar
    idx = np.stack((row + b, row + (b + 1) % n_bins, row + (b - 1) % n_bins), axis=-1)
    val = np.stack((reading, alias * reading, (1.0 - alias) * reading), axis=-1)
    lidar = np.zeros(n * n_props * n_bins)
    np.maximum.at(lidar, idx.ravel(), val.ravel())
    return lidar.reshape(n, n_props, n_bins), labels


def wall_sensor(robot_xy: np.ndarray, bound: float) -> np.ndarray:
    """DeepLTL's boundary sensor: (N, 4) = exp(−|x − b|), exp(−|x + b|), exp(−|y − b|), exp(−|y + b|)."""
    x, y = robot_xy[:, 0], robot_xy[:, 1]
    return np.exp(-np.abs(np.stack((x - bound, x + bound, y - bound, y + bound), axis=1)))


def observation(
    imu: np.ndarray, robot_xy: np.ndarray, robot_yaw: np.ndarray, zone_xy: np.ndarray, params: ZoneParams
) -> tuple[np.ndarray, np.ndarray]:
    """The flat observation (N, obs_dim) and the labels (N, P).

    Layout of one row (spec §3.3, safety-gym's sorted-key flattening): accelerometer 0–2,
    gyro 3–5, magnetometer 6–8, velocimeter 9–11 (all in the robot-site frame, unnormalised),
    then one lidar per proposition in sorted order (16 values each; for ZoneEnv J, R, W, Y at
    12–27, 28–43, 44–59, 60–75), then, for DeepLTL's variant only, the 4-value wall sensor.
    """
    lidar, labels = zone_readings(robot_xy, robot_yaw, zone_xy, params)
    n = imu.shape[0]
    parts = [imu, lidar.reshape(n, -1)]
    if params.wall_sensor:
        assert params.out_of_bounds is not None
        parts.append(wall_sensor(robot_xy, params.out_of_bounds))
    return np.concatenate(parts, axis=1), labels
