"""Double DQN's `goal_inputs: propositions` on MiniGrid's `roles` observation: the Q-network reads
each proposition's map through the role the goal gives it, so renaming the colours changes no
value; it is rebuilt from its spec, gives LSPI goal-dependent features, and is refused where the
observation has no maps."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import ltlx.envs.registry  # noqa: F401  (registers the ids)
from ltlx.agents.build import LearnerMismatch, build_learner, make_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

INFO = ENVS["minigrid"]
PROPS = INFO.propositions
LAYOUT = GoalLayout(PROPS, GoalSpace.FULL)
BLOCKS = INFO.proposition_blocks({"observation": "roles"})


def _env() -> gym.Env:
    return gym.make(INFO.gym_id, observation="roles")


def _agent(seed: int = 0, goal_inputs: str = "propositions"):  # type: ignore[no-untyped-def]
    torch.manual_seed(seed)
    env = _env()
    return make_learner("dqn", env.observation_space, env.action_space, LAYOUT.dim, sac=SACConfig(),
                        dqn=DQNConfig(goal_inputs=goal_inputs), proposition_inputs=BLOCKS)  # fmt: skip


def _observations(n: int) -> np.ndarray:
    env, rng = _env(), np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    rows = [obs]
    while len(rows) < n:
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(7)))
        rows.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
    return np.stack(rows)


def _swap_colours(obs: np.ndarray, goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each red proposition's map and goal entries exchanged with its green counterpart's."""
    order = [PROPS.index(p.replace("red", "@").replace("green", "red").replace("@", "green")) for p in PROPS]
    out = obs.copy()
    for k, src in enumerate(order):
        (a, b), (c, d) = BLOCKS[k], BLOCKS[src]
        out[:, a:b] = obs[:, c:d]
    types = len(LAYOUT.types)
    return out, goals.reshape(len(goals), -1, types)[:, order].reshape(len(goals), -1)


def test_the_blocks_follow_the_symbolic_view_one_per_proposition() -> None:
    assert len(BLOCKS) == len(PROPS) and BLOCKS[0] == (147, 199) and BLOCKS[-1][1] == _env().observation_space.shape[0]
    assert INFO.proposition_blocks({"observation": "symbolic"}) == () and INFO.proposition_inputs == ()


def test_renaming_the_colours_changes_no_value() -> None:
    """Colour-swapped maps and goals give the same Q-values: one skill serves both doors. The
    symbolic view before the maps names the colours, so it is zeroed here and the maps alone
    describe the situation."""
    agent = _agent()
    obs = _observations(24)
    obs[:, :147] = 0
    goals = LAYOUT.encode_many(
        [Goal.of(reach={"facing_red_door": True}, maintain={"holding_red_key": True}), Goal.of(reach={"green_door_unlocked": True})] * 12
    )
    obs2, goals2 = _swap_colours(obs, goals)
    assert not np.array_equal(goals, goals2) and not np.array_equal(obs, obs2)
    np.testing.assert_allclose(agent.value(obs2, goals2), agent.value(obs, goals), rtol=1e-5, atol=1e-6)
    flat = _agent(goal_inputs="flat")
    assert not np.allclose(flat.value(obs2, goals2), flat.value(obs, goals), atol=1e-4)


def test_the_learner_is_rebuilt_from_its_spec_and_gives_lspi_goal_dependent_features() -> None:
    agent = _agent()
    spec = agent.spec()
    assert spec["proposition_inputs"] == [list(b) for b in BLOCKS] and spec["goal_dim"] == LAYOUT.dim
    rebuilt = build_learner(spec)
    rebuilt.load_state_dict(agent.state_dict())
    obs = _observations(6)
    goals = LAYOUT.encode_many([Goal.of(reach={"facing_green_door": True})] * 6)
    np.testing.assert_array_equal(rebuilt.value(obs, goals), agent.value(obs, goals))
    frozen = agent.frozen_features()
    o = torch.as_tensor(obs)
    with_goal, without = frozen(o, torch.as_tensor(goals[0])), frozen(o)
    assert with_goal.shape == without.shape == (6, agent.config.hidden[-1]) and not torch.allclose(with_goal, without)


def test_settings_that_cannot_work_are_refused() -> None:
    with pytest.raises(ValueError, match="goal_inputs must be one of"):
        DQNConfig(goal_inputs="sets")
    with pytest.raises(ValueError, match="encoder 'onehot' moves them"):
        DQNConfig(goal_inputs="propositions", encoder="onehot")
    sym = gym.make(INFO.gym_id, observation="symbolic")
    with pytest.raises(LearnerMismatch, match="no block per proposition"):
        make_learner("dqn", sym.observation_space, sym.action_space, LAYOUT.dim, sac=SACConfig(),
                     dqn=DQNConfig(goal_inputs="propositions"), env_name="minigrid")  # fmt: skip


def test_goals_on_one_object_with_different_relations_are_told_apart() -> None:
    """reach(facing_red_door) and reach(red_door_unlocked) name the same door: their blocks differ
    only in the relation bits, and the Q-network must still give them different values."""
    agent = _agent()
    obs = _observations(8)
    face = LAYOUT.encode_many([Goal.of(reach={"facing_red_door": True})] * 8)
    unlock = LAYOUT.encode_many([Goal.of(reach={"red_door_unlocked": True})] * 8)
    assert not np.allclose(agent.value(obs, face), agent.value(obs, unlock), atol=1e-4)
