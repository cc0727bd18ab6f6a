"""The scripted ZoneEnv oracle: lidar decoding, solving simple tasks in the real env, avoiding, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.envs.zones.env import ZoneEnv
from ltlx.envs.zones.layout import sample_layout
from ltlx.envs.zones.params import variant_params
from ltlx.envs.zones.sensors import zone_readings
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.loaders import PolicyLoadError, scripted_policy
from ltlx.eval.zones_oracle import ZoneOracle, decode_lidar
from ltlx.taskgraph.compile import compile_formula

PARAMS = variant_params("ltl2action")
PROPS = PARAMS.propositions  # J, R, W, Y


def _ego(zone: np.ndarray, pos: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    d = zone - pos
    return np.array([c * d[0] + s * d[1], c * d[1] - s * d[0]])


@pytest.mark.parametrize("variant", ["ltl2action", "deepltl"])
def test_decoding_recovers_the_nearest_zone_of_every_colour(variant):
    params = variant_params(variant)
    rng = np.random.default_rng(3)
    exact = total = 0
    for _ in range(200):
        layout = sample_layout(rng, params)
        pos, yaw = rng.uniform(-2.2, 2.2, 2), float(rng.uniform(0, 2 * math.pi))
        zones = layout.zone_array(params.propositions)
        lidar, _ = zone_readings(pos[None], np.array([yaw]), zones[None], params)
        for j in range(len(params.propositions)):
            truth = min((_ego(z, pos, yaw) for z in zones[2 * j : 2 * j + 2]), key=np.linalg.norm)
            decoded = decode_lidar(lidar[0, j], params.lidar_gain)
            total += 1
            exact += bool(np.linalg.norm(decoded[0] - truth) < 1e-9)
    # Exact unless the twin zone corrupts both neighbour bins of the nearer one (about 1 %).
    assert exact / total > 0.97


def _suite(formula: str, seeds: range) -> TaskSuite:
    tasks = tuple(SuiteTask(name=f"t{s}", formula=formula, layout_seed=s) for s in seeds)
    return TaskSuite(name="unit", description="", env="zones", gamma=0.998, tasks=tasks)


@pytest.mark.parametrize("formula", ["F J", "!Y U J"])
def test_solves_simple_tasks_in_the_real_env_within_a_step_bound(formula):
    rows = evaluate_suite(ZoneOracle(PARAMS), _suite(formula, range(6)), episodes=6, seed=0, num_envs=6, max_steps=400)
    assert [r.success for r in rows] == [True] * 6
    assert max(r.steps for r in rows) < 400


def test_drives_around_a_forbidden_zone_on_the_straight_line():
    # The Y zone sits midway on the line robot → J; the other zones are far off that line.
    layout = {
        "robot_pos": [-1.6, 0.0],
        "robot_yaw": 0.0,
        "zones": {"J": [[1.6, 0.0], [1.6, -1.8]], "Y": [[0.0, 0.0], [-1.5, 1.8]], "R": [[-1.5, -1.8], [0.0, 1.8]], "W": [[1.6, 1.8], [0.0, -1.8]]},
    }
    compiled = compile_formula("!Y U J", propositions=PROPS)
    env = ZoneEnv()
    obs, info = env.reset(options=layout)
    oracle = ZoneOracle(PARAMS)
    label = np.array([p in info["label"] for p in PROPS])
    oracle.reset(0, compiled, obs, label)
    closest_to_y = math.inf
    for _ in range(500):
        obs, _, _, _, info = env.step(oracle.act(obs[None], label[None])[0])
        label = np.array([p in info["label"] for p in PROPS])
        closest_to_y = min(closest_to_y, float(np.linalg.norm(env.robot_pos - np.array([0.0, 0.0]))))
        assert "Y" not in info["label"]
        if "J" in info["label"]:
            break
    assert "J" in info["label"]
    # It went around, not through: the detour keeps the zone radius plus part of the margin.
    assert PARAMS.zone_radius < closest_to_y < PARAMS.zone_radius + 0.4


def test_the_same_layouts_give_the_same_rows():
    suite = _suite('!J U ("W" & (!Y U "R"))', range(10, 14))
    first = evaluate_suite(ZoneOracle(PARAMS), suite, episodes=4, seed=0, num_envs=4)
    second = evaluate_suite(ZoneOracle(PARAMS, seed=0), suite, episodes=4, seed=1, num_envs=2)
    assert first == second
    assert all(r.success for r in first)


def test_registered_as_the_oracle_of_both_zone_envs():
    assert isinstance(scripted_policy("oracle", "zones"), ZoneOracle)
    deepltl = scripted_policy("oracle", "zones-deepltl")
    assert isinstance(deepltl, ZoneOracle) and deepltl.params.zone_radius == 0.4
    with pytest.raises(PolicyLoadError, match="oracle"):
        scripted_policy("oracle", "minigrid")
