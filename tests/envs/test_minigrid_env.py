"""Behaviour of `ltlx/MiniGrid-TwoKeysTwoDoors-v0`: API checks, determinism, layouts, observations,
and a scripted walk through the task in which every proposition flip is asserted."""

from __future__ import annotations

import ast
import pathlib

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from minigrid.core.actions import Actions as MiniGridActions
from minigrid.core.world_object import Key
from minigrid.minigrid_env import MiniGridEnv

import ltlx.envs.registry  # noqa: F401  (registers the id)
from ltlx.envs.catalog import ENVS
from ltlx.envs.minigrid import (
    REFERENCE_LAYOUT,
    Action,
    TwoKeysLayout,
    TwoKeysTwoDoorsEnv,
    label,
    sample_layout,
)

ENV_ID = "ltlx/MiniGrid-TwoKeysTwoDoors-v0"
A = Action


def make(**kwargs: object) -> gym.Env:
    return gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("observation", ["rgb", "symbolic", "full"])
def test_check_env_passes(observation: str) -> None:
    env = make(observation=observation)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert env.action_space == gym.spaces.Discrete(7)
    assert isinstance(info["label"], tuple)


def test_observation_spaces_and_render_sizes() -> None:
    rgb = make()
    assert rgb.observation_space.shape == (56, 56, 3)
    assert make(obs_tile_size=4).observation_space.shape == (28, 28, 3)
    sym = make(observation="symbolic")
    assert sym.observation_space.shape == (7, 7, 3)
    frame_env = make(render_mode="rgb_array")
    frame_env.reset(seed=0)
    assert frame_env.render().shape == (7 * 32, 13 * 32, 3)
    with pytest.raises(ValueError):
        make(observation="pixels")


def test_propositions_come_from_the_catalog() -> None:
    env = make(observation="symbolic")
    assert env.unwrapped.propositions == ENVS["minigrid"].propositions
    assert list(env.unwrapped.propositions) == sorted(env.unwrapped.propositions)


def test_seeded_determinism_and_layout_variety() -> None:
    def rollout(seed: int) -> list[tuple[object, ...]]:
        env = make(observation="symbolic")
        obs, info = env.reset(seed=seed)
        rng = np.random.default_rng(99)
        trace: list[tuple[object, ...]] = [(obs.tobytes(), info["label"])]
        for _ in range(300):
            obs, reward, terminated, truncated, info = env.step(int(rng.integers(7)))
            trace.append((obs.tobytes(), reward, terminated, truncated, info["label"]))
        return trace

    assert rollout(5) == rollout(5)
    assert rollout(5) != rollout(6)
    env = make(observation="symbolic")
    layouts = set()
    for seed in range(20):
        env.reset(seed=seed)
        layouts.add(env.unwrapped.layout)
    assert len(layouts) >= 15


def test_layout_seed_pins_the_layout_of_reset_seed() -> None:
    free = make(observation="symbolic")
    free.reset(seed=7)
    pinned = make(observation="symbolic", layout_seed=7)
    for seed in (0, 1, 123):
        pinned.reset(seed=seed)
        assert pinned.unwrapped.layout == free.unwrapped.layout
    fixed = make(observation="symbolic", layout=REFERENCE_LAYOUT)
    fixed.reset(seed=4)
    assert fixed.unwrapped.layout == REFERENCE_LAYOUT
    with pytest.raises(ValueError):
        make(layout=REFERENCE_LAYOUT, layout_seed=1)


def test_a_config_names_the_reference_layout_and_a_wrong_name_is_refused() -> None:
    named = make(observation="symbolic", layout="reference")
    for seed in (0, 5):
        named.reset(seed=seed)
        assert named.unwrapped.layout == REFERENCE_LAYOUT
    with pytest.raises(ValueError, match="unknown layout 'paper'; named layouts: reference"):
        make(observation="symbolic", layout="paper")


def test_sampled_layouts_obey_the_rules_and_cover_the_variants() -> None:
    rng = np.random.default_rng(0)
    layouts = [sample_layout(rng) for _ in range(500)]  # __post_init__ validates each one
    assert {lay.red_door_y for lay in layouts} == {1, 2, 3, 4, 5}
    assert {lay.green_door_y for lay in layouts} == {1, 2, 3, 4, 5}
    green_in_middle = sum(lay.green_key[0] > 4 for lay in layouts)
    assert 150 < green_in_middle < 350
    assert {lay.agent_dir for lay in layouts} == {0, 1, 2, 3}
    for lay in layouts:
        assert lay.red_key not in lay.doorway_cells and lay.green_key not in lay.doorway_cells


@pytest.mark.parametrize(
    "bad",
    [
        {"red_key": (5, 1)},  # red key outside the left room
        {"green_key": (10, 2)},  # green key in the right room
        {"green_key": (3, 3)},  # in front of the red door
        {"agent_pos": (1, 1)},  # on the red key
        {"agent_dir": 4},
        {"red_door_y": 0},
    ],
)
def test_layout_validation_rejects_rule_breaks(bad: dict[str, object]) -> None:
    fields = {
        "red_door_y": 3, "green_door_y": 3, "red_key": (1, 1),
        "green_key": (2, 5), "agent_pos": (2, 3), "agent_dir": 0,
    }
    with pytest.raises(ValueError):
        TwoKeysLayout(**(fields | bad))


# Reference layout (doors at y = 3, red key (1, 1), green key (2, 5), agent (2, 3) facing +x).
# Each row: action, expected label afterwards, expected agent cell afterwards.
F_RD, F_RK, F_GK, F_GD, F_W = "facing_red_door", "facing_red_key", "facing_green_key", "facing_green_door", "facing_wall"
H_R, H_G, U_R, U_G = "holding_red_key", "holding_green_key", "red_door_unlocked", "green_door_unlocked"
SCRIPT: list[tuple[Action, set[str], tuple[int, int]]] = [
    (A.FORWARD, {F_RD}, (3, 3)),
    (A.TOGGLE, {F_RD}, (3, 3)),  # no key: the locked door stays locked
    (A.FORWARD, {F_RD}, (3, 3)),  # a locked door blocks
    (A.BACKWARD, set(), (2, 3)),  # Backward keeps the direction
    (A.BACKWARD, set(), (1, 3)),
    (A.BACKWARD, set(), (1, 3)),  # Backward into the wall does nothing
    (A.TURN_LEFT, set(), (1, 3)),  # now facing up
    (A.TURN_LEFT, {F_W}, (1, 3)),
    (A.TURN_RIGHT, set(), (1, 3)),
    (A.FORWARD, {F_RK}, (1, 2)),
    (A.PICKUP, {H_R}, (1, 2)),
    (A.PICKUP, {H_R}, (1, 2)),  # nothing in front
    (A.TURN_RIGHT, {H_R}, (1, 2)),
    (A.FORWARD, {H_R}, (2, 2)),
    (A.FORWARD, {F_W, H_R}, (3, 2)),  # the wall between the rooms is in front
    (A.TURN_RIGHT, {H_R}, (3, 2)),
    (A.FORWARD, {H_R}, (3, 3)),
    (A.TURN_LEFT, {F_RD, H_R}, (3, 3)),
    (A.DROP, {F_RD, H_R}, (3, 3)),  # cannot drop onto a door
    (A.TOGGLE, {F_RD, H_R, U_R}, (3, 3)),  # unlocks and opens; the key is kept
    (A.TOGGLE, {F_RD, H_R, U_R}, (3, 3)),  # closes; stays unlocked
    (A.FORWARD, {F_RD, H_R, U_R}, (3, 3)),  # a closed door blocks
    (A.TOGGLE, {F_RD, H_R, U_R}, (3, 3)),  # opens again
    (A.TURN_RIGHT, {H_R, U_R}, (3, 3)),  # facing down, (3, 4) empty
    (A.DROP, {F_RK, U_R}, (3, 3)),  # red key now on (3, 4)
    (A.TURN_RIGHT, {U_R}, (3, 3)),
    (A.FORWARD, {U_R}, (2, 3)),
    (A.TURN_LEFT, {U_R}, (2, 3)),
    (A.FORWARD, {F_GK, U_R}, (2, 4)),
    (A.PICKUP, {H_G, U_R}, (2, 4)),
    (A.TURN_LEFT, {F_RK, H_G, U_R}, (2, 4)),
    (A.PICKUP, {F_RK, H_G, U_R}, (2, 4)),  # one-item inventory: nothing changes
    (A.TURN_LEFT, {H_G, U_R}, (2, 4)),
    (A.FORWARD, {H_G, U_R}, (2, 3)),
    (A.TURN_RIGHT, {H_G, U_R}, (2, 3)),
    (A.FORWARD, {F_RD, H_G, U_R}, (3, 3)),
    (A.FORWARD, {H_G, U_R}, (4, 3)),  # standing in the open red doorway
    (A.TURN_LEFT, {F_W, H_G, U_R}, (4, 3)),
    (A.BACKWARD, {F_W, H_G, U_R}, (4, 3)),  # (4, 4) is wall: backing into it does nothing
    (A.TURN_RIGHT, {H_G, U_R}, (4, 3)),
    (A.FORWARD, {H_G, U_R}, (5, 3)),
    (A.FORWARD, {H_G, U_R}, (6, 3)),
    (A.FORWARD, {F_GD, H_G, U_R}, (7, 3)),
    (A.TOGGLE, {F_GD, H_G, U_R, U_G}, (7, 3)),
]


def test_scripted_walk_flips_each_proposition_exactly_when_it_should() -> None:
    env = make(observation="symbolic", layout=REFERENCE_LAYOUT)
    _, info = env.reset(seed=0)
    assert info["label"] == ()
    base = env.unwrapped
    for i, (action, expected, pos) in enumerate(SCRIPT):
        obs, reward, terminated, truncated, info = env.step(action)
        assert info["label"] == tuple(sorted(expected)), f"step {i}: {action.name}"
        assert tuple(base.agent_pos) == pos, f"step {i}: {action.name}"
        last = i == len(SCRIPT) - 1
        assert terminated is last and reward == (1.0 if last else 0.0), f"step {i}"
        assert not truncated
    assert base.step_count == len(SCRIPT)
    assert base.held_colours == {"red", "green"}


def test_wrong_key_does_not_unlock_the_green_door() -> None:
    env = make(observation="symbolic", layout=REFERENCE_LAYOUT)
    env.reset(seed=0)
    base = env.unwrapped
    base.grid.set(*base.red_key.cur_pos, None)
    base.carrying = base.red_key
    base.agent_pos, base.agent_dir = (7, 3), 0
    _, _, terminated, _, info = env.step(A.TOGGLE)
    assert base.green_door.is_locked and not terminated
    assert info["label"] == ("facing_green_door", "holding_red_key")


def test_symbolic_observation_encodes_front_cell_and_inventory() -> None:
    env = make(observation="symbolic", layout=REFERENCE_LAYOUT)
    obs, _ = env.reset(seed=0)
    assert tuple(obs[3, 6]) == (1, 0, 0)  # empty hands
    # Walk to face the red key and pick it up: (1, 3) → up → (1, 2).
    for action in (A.BACKWARD, A.TURN_LEFT, A.FORWARD):
        obs, *_ = env.step(action)
    assert tuple(obs[3, 5]) == (5, 0, 0)  # key, red, in front
    obs, *_ = env.step(A.PICKUP)
    assert tuple(obs[3, 6]) == (5, 0, 0)  # carried red key in the agent's own cell
    assert tuple(obs[3, 5]) == (1, 0, 0)


def test_rgb_observation_changes_with_the_view() -> None:
    env = make(layout=REFERENCE_LAYOUT)
    obs0, _ = env.reset(seed=0)
    assert obs0.dtype == np.uint8 and obs0.max() > 0
    obs1, *_ = env.step(A.TURN_LEFT)
    assert not np.array_equal(obs0, obs1)
    obs2, *_ = env.step(A.TURN_RIGHT)
    assert np.array_equal(obs0, obs2)


def test_truncation_at_max_steps() -> None:
    env = make(observation="symbolic", max_steps=5)
    env.reset(seed=0)
    flags = [env.step(A.TURN_LEFT)[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]
    with pytest.raises(ValueError):
        make(max_steps=0)


def test_shared_actions_match_minigrid_step() -> None:
    """The six actions the paper shares with MiniGrid behave exactly as `MiniGridEnv.step`."""
    to_minigrid = {
        A.FORWARD: MiniGridActions.forward, A.TURN_LEFT: MiniGridActions.left,
        A.TURN_RIGHT: MiniGridActions.right, A.PICKUP: MiniGridActions.pickup,
        A.DROP: MiniGridActions.drop, A.TOGGLE: MiniGridActions.toggle,
    }
    shared = list(to_minigrid)
    for seed in range(4):
        ours = TwoKeysTwoDoorsEnv(observation="symbolic")
        ref = TwoKeysTwoDoorsEnv(observation="symbolic")
        ref.actions = MiniGridActions  # MiniGridEnv.step compares against self.actions
        ours.reset(seed=seed)
        ref.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(400):
            action = shared[int(rng.integers(len(shared)))]
            obs_a, *_ = ours.step(action)
            obs_b, *_ = MiniGridEnv.step(ref, to_minigrid[action])
            assert np.array_equal(obs_a, obs_b)
            assert tuple(ours.agent_pos) == tuple(ref.agent_pos) and ours.agent_dir == ref.agent_dir
            assert np.array_equal(ours.grid.encode(), ref.grid.encode())
            assert (ours.carrying is None) == (ref.carrying is None)


def test_labels_only_name_catalog_propositions_on_random_walks() -> None:
    env = make(observation="symbolic")
    props = set(ENVS["minigrid"].propositions)
    seen: set[str] = set()
    rng = np.random.default_rng(1)
    for seed in range(5):
        _, info = env.reset(seed=seed)
        for _ in range(400):
            *_, info = env.step(int(rng.integers(7)))
            assert set(info["label"]) <= props
            assert info["label"] == label(env.unwrapped)
            seen |= set(info["label"])
    assert {"facing_wall", "facing_red_key", "facing_red_door"} <= seen


def test_minigrid_package_respects_the_layering() -> None:
    """envs/minigrid may use ltl/automaton/taskgraph/envs but not agents, train, cli, or spot."""
    banned = ("spot", "ltlx.agents", "ltlx.train", "ltlx.eval", "ltlx.plots", "ltlx.cli")
    package = pathlib.Path(ltlx.envs.__file__).parent / "minigrid"
    for path in package.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for name in names:
                assert not any(name == b or name.startswith(b + ".") for b in banned), (path.name, name)


def test_key_objects_are_fresh_each_reset() -> None:
    env = make(observation="symbolic", layout=REFERENCE_LAYOUT)
    env.reset(seed=0)
    first = env.unwrapped.red_door
    first.is_locked = False
    env.reset(seed=0)
    assert env.unwrapped.red_door is not first and env.unwrapped.red_door.is_locked
    assert isinstance(env.unwrapped.red_key, Key) and env.unwrapped.held_colours == frozenset()


def test_full_observation_is_the_whole_grid_with_the_agent_and_its_key() -> None:
    """Along the solver's plan, the full observation encodes every object where the env has it,
    the agent's cell as (agent, carried colour or EMPTY_HANDS, direction), and the doors' states."""
    from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

    from ltlx.envs.minigrid.solver import solve
    from ltlx.envs.minigrid.two_keys import EMPTY_HANDS

    env = make(observation="full")
    assert env.observation_space.shape == (13, 7, 3)
    obs, _ = env.reset(seed=11)
    plan = solve(env)
    carried_colours = set()
    for action in [None, *plan]:
        if action is not None:
            obs, *_ = env.step(int(action))
        u = env.unwrapped
        assert env.observation_space.contains(obs)
        x, y = u.agent_pos
        held = EMPTY_HANDS if u.carrying is None else COLOR_TO_IDX[u.carrying.color]
        assert tuple(obs[x, y]) == (OBJECT_TO_IDX["agent"], held, u.agent_dir)
        assert (obs[..., 0] == OBJECT_TO_IDX["agent"]).sum() == 1
        for door in (u.red_door, u.green_door):
            dx, dy = door.cur_pos
            if (dx, dy) != (x, y):
                assert tuple(obs[dx, dy]) == door.encode()
        keys_on_floor = (obs[..., 0] == OBJECT_TO_IDX["key"]).sum()
        assert keys_on_floor == 2 - (u.carrying is not None)
        if u.carrying is not None:
            carried_colours.add(u.carrying.color)
    assert carried_colours == {"red", "green"}


def test_roles_observation_is_the_view_then_a_map_per_proposition() -> None:
    """Along the solver's plan, the `roles` observation starts with the symbolic view of the same
    state, and each proposition's map marks exactly the view cells showing its object: doors by
    state + 1, keys (the carried one at the agent's own cell) and walls by 1; three bits after the
    map name the relation (facing, holding, unlocked)."""
    from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

    from ltlx.envs.minigrid.solver import solve

    roles, sym = make(observation="roles"), make(observation="symbolic")
    blocks = ENVS["minigrid"].proposition_blocks({"observation": "roles"})
    assert roles.observation_space.shape == (blocks[-1][1],)
    obs, _ = roles.reset(seed=11)
    view, _ = sym.reset(seed=11)
    door_seen = 0
    for action in [None, *solve(roles)]:
        if action is not None:
            obs, *_ = roles.step(int(action))
            view, *_ = sym.step(int(action))
        assert roles.observation_space.contains(obs)
        np.testing.assert_array_equal(obs[:147], view.reshape(-1))
        for prop, (a, b) in zip(ENVS["minigrid"].propositions, blocks, strict=True):
            kind = "wall" if prop == "facing_wall" else ("door" if "door" in prop else "key")
            cells = view[..., 0] == OBJECT_TO_IDX[kind]
            if kind != "wall":
                cells &= view[..., 1] == COLOR_TO_IDX["red" if "red" in prop else "green"]
            want = np.where(cells, view[..., 2] + 1 if kind == "door" else 1, 0)
            np.testing.assert_array_equal(obs[a : a + 49], want.reshape(-1), err_msg=prop)
            relation = [r in prop for r in ("facing", "holding", "unlocked")]
            np.testing.assert_array_equal(obs[a + 49 : b], relation, err_msg=prop)
        door_seen += int(obs[blocks[0][0] : blocks[0][1]].any())
    assert door_seen > 0  # the green door's map was not empty all along
    carried = roles.unwrapped.carrying
    assert carried is not None and carried.color == "green"
    green_key = blocks[ENVS["minigrid"].propositions.index("holding_green_key")]
    assert obs[green_key[0] + 3 * 7 + 6] == 1  # the agent's own cell [3, 6] shows the key it carries
