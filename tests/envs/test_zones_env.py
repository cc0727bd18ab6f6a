"""Single ZoneEnv: gymnasium contract, physics figures (spec §1.5), layouts, labels, variants."""

from __future__ import annotations

import ast
import math
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlx.envs.registry  # noqa: F401  (registers the ids)
from ltlx.envs.catalog import ENVS
from ltlx.envs.zones.layout import sample_layout
from ltlx.envs.zones.params import variant_params

IDS = ("ltlx/Zones-v0", "ltlx/ZonesDeepLTL-v0")
CORNER_ZONES = {  # zones out of the robot's way for the physics tests
    "J": [[-1.9, 1.9], [1.9, 1.9]],
    "R": [[-1.9, -1.9], [1.9, -1.9]],
    "W": [[0.0, 1.9], [0.0, -1.9]],
    "Y": [[-1.9, 0.9], [1.9, 0.9]],
}


def _placed(env_id: str = "ltlx/Zones-v0", pos=(-2.2, 0.0), yaw=0.0):
    env = gym.make(env_id)
    zones = CORNER_ZONES if env_id == "ltlx/Zones-v0" else None
    options = {"robot_pos": list(pos), "robot_yaw": yaw} | ({"zones": zones} if zones else {})
    obs, info = env.reset(seed=0, options=options)
    return env, obs, info


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_label_interface_and_spaces(env_id):
    env = gym.make(env_id)
    name = "zones" if env_id == "ltlx/Zones-v0" else "zones-deepltl"
    assert env.unwrapped.propositions == ENVS[name].propositions
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    _, info = env.reset(seed=1)
    assert info["label"] == ()
    for _ in range(5):
        _, reward, _, _, info = env.step(env.action_space.sample())
        assert reward == 0.0 and isinstance(info["label"], tuple)


def test_full_thrust_speed_and_time_constant():
    """Spec §1.5: forward force 0.015 N against damping 0.01 → 1.5 m/s, τ = m/c ≈ 0.52 s; 0.27/0.84/2.24 m after 25/50/100 steps."""
    env, _, _ = _placed()
    x0 = env.unwrapped.robot_pos[0]
    speeds, xs = [], []
    for _ in range(150):
        obs, *_ = env.step(np.array([1.0, 0.0], dtype=np.float32))
        speeds.append(obs[9])  # velocimeter, body-frame forward speed
        xs.append(env.unwrapped.robot_pos[0] - x0)
    assert speeds[-1] == pytest.approx(1.5, abs=0.01)  # 3 s ≈ 5.8 τ: within 0.5 % of top speed
    tau = -0.5 / math.log(1.0 - speeds[24] / 1.5)  # from the speed after 0.5 s (25 steps)
    assert tau == pytest.approx(0.52, abs=0.02)
    assert xs[24] == pytest.approx(0.27, abs=0.01)
    assert xs[49] == pytest.approx(0.84, abs=0.01)
    assert xs[99] == pytest.approx(2.24, abs=0.01)


def test_thrust_saturates_at_five_hundredths():
    """forcerange ±0.05 before gear 0.3: a[0] = 0.05 and a[0] = 1 give the same motion."""
    runs = []
    for a0 in (0.05, 1.0):
        env, _, _ = _placed()
        for _ in range(40):
            obs, *_ = env.step(np.array([a0, 0.0], dtype=np.float32))
        runs.append(obs)
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize(("a1", "rate"), [(1.0, 3.0), (0.5, 1.35), (0.2, 0.49)])
def test_yaw_rate_under_euler(a1, rate):
    """Spec §1.5 table (Euler integrator): 3.0 rad/s at a1 = 1; 1.35 and 0.49 rad/s at 0.5 and 0.2 (chattering servo)."""
    env, _, _ = _placed(pos=(0.0, 0.0))
    for _ in range(25):  # settle
        env.step(np.array([0.0, a1], dtype=np.float32))
    yaw0 = env.unwrapped.robot_yaw
    for _ in range(100):  # 2 s
        obs, *_ = env.step(np.array([0.0, a1], dtype=np.float32))
    assert (env.unwrapped.robot_yaw - yaw0) / 2.0 == pytest.approx(rate, abs=0.03)
    assert variant_params("ltl2action").timestep == env.unwrapped._robots.model.opt.timestep == 0.002


def test_magnetometer_gives_heading():
    for yaw in (0.3, 2.0, 4.5):
        _, obs, _ = _placed(pos=(0.0, 0.0), yaw=yaw)
        np.testing.assert_allclose(obs[6:9], [-0.5 * math.sin(yaw), -0.5 * math.cos(yaw), 0.0], atol=1e-9)


def test_solid_walls_stop_the_robot_but_not_in_deepltl():
    env, _, _ = _placed(pos=(1.5, 0.0))
    for _ in range(150):
        _, _, terminated, _, _ = env.step(np.array([1.0, 0.0], dtype=np.float32))
        assert not terminated
    assert 2.0 < env.unwrapped.robot_pos[0] < 2.4  # inner wall face at 2.4

    env, _, _ = _placed("ltlx/ZonesDeepLTL-v0", pos=(1.5, 0.0))
    for t in range(200):
        _, _, terminated, _, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        if terminated:
            break
    assert terminated and info["out_of_bounds"]
    assert 3.3 <= env.unwrapped.robot_pos[0] < 3.4


def test_time_limit_is_1000_steps():
    env = gym.make("ltlx/Zones-v0")
    env.reset(seed=0)
    zero = np.zeros(2, dtype=np.float32)
    truncated = [env.step(zero)[3] for _ in range(1000)]
    assert truncated[-1] and not any(truncated[:-1])


def test_labels_when_robot_sits_in_a_zone():
    env = gym.make("ltlx/Zones-v0")
    zones = CORNER_ZONES | {"R": [[0.0, 0.0], [1.9, -1.9]]}
    _, info = env.reset(options={"robot_pos": [0.24, 0.0], "robot_yaw": 0.0, "zones": zones})
    assert info["label"] == ("R",)
    _, info = env.reset(options={"robot_pos": [0.26, 0.0], "robot_yaw": 0.0, "zones": zones})
    assert info["label"] == ()
    # Driving west from x = 0.26 enters the R zone (radius 0.25) within a few steps.
    env.reset(options={"robot_pos": [0.6, 0.0], "robot_yaw": math.pi, "zones": zones})
    labels = [env.step(np.array([1.0, 0.0], dtype=np.float32))[4]["label"] for _ in range(40)]
    assert ("R",) in labels and labels[0] == ()


def test_seeded_layouts_and_trajectories_are_reproducible():
    a, b = gym.make("ltlx/Zones-v0"), gym.make("ltlx/Zones-v0")
    obs_a, _ = a.reset(seed=42)
    obs_b, _ = b.reset(seed=42)
    assert a.unwrapped.layout() == b.unwrapped.layout()
    np.testing.assert_array_equal(obs_a, obs_b)
    actions = np.random.default_rng(0).uniform(-1, 1, (50, 2)).astype(np.float32)
    for act in actions:
        np.testing.assert_array_equal(a.step(act)[0], b.step(act)[0])
    a.reset(seed=43)
    assert a.unwrapped.layout() != b.unwrapped.layout()
    # The next unseeded reset continues the seeded generator, as in gymnasium.
    a.reset(seed=42)
    b.reset(seed=42)
    a.reset()
    b.reset()
    assert a.unwrapped.layout() == b.unwrapped.layout()


def test_reset_options_place_exactly_and_round_trip():
    env = gym.make("ltlx/Zones-v0")
    env.reset(seed=7)
    layout = env.unwrapped.layout()
    obs, _ = env.reset(seed=999, options=layout)
    assert env.unwrapped.layout() == layout
    env.reset(seed=7)
    np.testing.assert_array_equal(obs, env.reset(seed=7)[0])
    # Only the robot fixed: zones are sampled around it, keeping the keepout rule.
    env.reset(seed=3, options={"robot_pos": [0.0, 0.0]})
    placed = env.unwrapped.layout()
    assert placed["robot_pos"] == [0.0, 0.0]
    for centres in placed["zones"].values():
        for x, y in centres:
            assert math.hypot(x, y) >= 0.95
    # Lower-case aliases of the catalog name the same colours.
    env.reset(options={"zones": {"r": [[1.0, 1.0], [-1.0, -1.0]]}})
    assert env.unwrapped.layout()["zones"]["R"] == [[1.0, 1.0], [-1.0, -1.0]]
    with pytest.raises(ValueError, match="unknown layout keys"):
        env.reset(options={"robot": [0, 0]})
    with pytest.raises(ValueError, match="needs 2 centres"):
        env.reset(options={"zones": {"J": [[0.0, 0.0]]}})


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["ltl2action", "deepltl"]))
def test_sampled_layouts_follow_the_placement_rules(seed, variant):
    """Spec §2.3: robot in [−2.1, 2.1]², zones in [−1.95, 1.95]², zone–zone ≥ 1.1, robot–zone ≥ 0.95, yaw in [0, 2π)."""
    params = variant_params(variant)
    layout = sample_layout(np.random.default_rng(seed), params)
    assert max(abs(v) for v in layout.robot_pos) <= 2.1
    assert 0.0 <= layout.robot_yaw < 2 * math.pi
    zones = layout.zone_array(params.propositions)
    assert zones.shape == (8, 2) and np.abs(zones).max() <= 1.95
    gaps = np.linalg.norm(zones[:, None] - zones[None], axis=-1)[np.triu_indices(8, 1)]
    assert gaps.min() >= 1.1
    assert np.linalg.norm(zones - np.array(layout.robot_pos), axis=1).min() >= 0.95


def test_zones_package_never_imports_spot_or_higher_layers():
    forbidden = ("spot", "ltlx.agents", "ltlx.train", "ltlx.eval", "ltlx.cli", "ltlx.plots")
    for path in Path(ltlx.envs.__file__).parent.joinpath("zones").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                assert not name.startswith(forbidden), f"{path.name} imports {name}"


_RENDER_SCRIPT = """
import math, sys, numpy as np, gymnasium as gym, ltlx.envs.registry
env = gym.make("ltlx/Zones-v0", render_mode="rgb_array")
zones = {"J": [[-1.9, 1.9], [1.9, 1.9]], "R": [[1.0, -1.0], [1.9, -1.9]], "W": [[0.0, 1.9], [0.0, -1.9]], "Y": [[-1.9, 0.9], [1.9, 0.9]]}
env.reset(options={"robot_pos": [-1.0, -1.0], "robot_yaw": 0.0, "zones": zones})
img = env.render()
h, w, _ = img.shape
half = 2.8  # view half-width: wall outer face 2.6 + 0.2
col, row = int(w / 2 + 1.0 / half * w / 2), int(h / 2 + 1.0 / half * h / 2)
r, g, b = (int(v) for v in img[row, col])
print(h, w, r, g, b)
"""


def test_rgb_array_rendering_where_opengl_exists():
    """Renders in a subprocess because MUJOCO_GL is read when mujoco is first imported."""
    failures = []
    for backend in ("egl", "osmesa"):
        proc = subprocess.run(
            [sys.executable, "-c", _RENDER_SCRIPT],
            env={**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend},
            capture_output=True,
            text=True,
            timeout=120,
        )
        if proc.returncode == 0:
            h, w, r, g, b = (int(v) for v in proc.stdout.split())
            assert (h, w) == (480, 480)
            assert r > g + 30 and r > b + 30, f"pixel at the R zone centre is {(r, g, b)}, not reddish"
            return
        failures.append(f"{backend}: {proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else proc.returncode}")
    pytest.skip("no OpenGL backend for MuJoCo's renderer (" + "; ".join(failures) + ")")


def test_a_zone_is_on_the_line_only_inside_the_middle_of_the_way_and_near_its_centre() -> None:
    from ltlx.envs.zones.layout import zone_on_the_line

    start, target = np.array([1.0, 1.0]), np.array([3.0, 1.0])
    assert zone_on_the_line(start, target, np.array([[2.0, 1.15]]))
    assert not zone_on_the_line(start, target, np.array([[2.0, 1.3]]))  # 0.3 m off: a drive grazes it at most
    assert not zone_on_the_line(start, target, np.array([[1.2, 1.0]]))  # at the start
    assert not zone_on_the_line(start, target, np.array([[2.9, 1.0]]))  # at the target
    assert not zone_on_the_line(start, target, np.array([[0.0, 1.0]]))  # behind the robot
    assert zone_on_the_line(start, target, np.array([[5.0, 5.0], [1.5, 0.9]]))  # any of several
    assert not zone_on_the_line(start, start, np.array([[1.0, 1.0]]))  # no line at all
