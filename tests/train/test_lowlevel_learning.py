"""Behavioural learning tests: both learners learn reach-with-maintain goals on the toy envs."""

from __future__ import annotations

import functools
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from gymnasium.vector import AutoresetMode
from toy_runs import run_toy

from ltlx.config.schema import AgentConfig
from ltlx.train.lowlevel import LowLevelConfig

RANDOM_POLICY_SUCCESS = 0.2  # the untrained policies' success on the same 100 eval pairs is 0.19


@pytest.mark.slow  # 80-95 s each on the shared 2-core CPU; runs with `bash scripts/test.sh --slow`
@pytest.mark.parametrize(("algo", "updates_per_step"), [("dqn", 1.0), ("sac", 0.5)])
def test_learner_reaches_095_success_on_reach_with_maintain_goals(tmp_path: Path, algo: str, updates_per_step: float) -> None:
    learner = AgentConfig(batch_size=128, learning_starts=500, updates_per_step=updates_per_step, num_threads=1)
    cfg = LowLevelConfig(total_steps=15_000, seed=0, learner=learner, eval_every=7_500, eval_episodes=100, checkpoint_every=100_000)
    result, _ = run_toy(tmp_path, algo, cfg)
    df = pd.read_csv(result.metrics_path)
    assert list(df["step"]) == [0, 7_500, 15_000]
    assert df["eval/success_rate"].iloc[0] < RANDOM_POLICY_SUCCESS
    assert result.final_eval["eval/success_rate"] >= 0.95
    assert result.final_eval["eval/violation_rate"] <= 0.05
    assert not df.iloc[1:].isna().any().any()


def test_same_seed_gives_identical_runs_on_cpu(tmp_path: Path) -> None:
    learner = AgentConfig(batch_size=32, learning_starts=200, updates_per_step=0.5, num_threads=1)
    cfg = LowLevelConfig(total_steps=1_200, seed=5, learner=learner, eval_every=600, eval_episodes=8, checkpoint_every=100_000)
    a, buf_a = run_toy(tmp_path / "a", "sac", cfg)
    b, buf_b = run_toy(tmp_path / "b", "sac", cfg)
    da, db = pd.read_csv(a.metrics_path), pd.read_csv(b.metrics_path)
    keep = [c for c in da.columns if not c.startswith("time/")]
    pd.testing.assert_frame_equal(da[keep], db[keep])
    for k in buf_a._data:
        np.testing.assert_array_equal(buf_a._data[k], buf_b._data[k])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_collected_segments_never_cross_episode_or_goal_boundaries(tmp_path: Path, mode: AutoresetMode) -> None:
    learner = AgentConfig(batch_size=32, learning_starts=10_000, num_threads=1)
    cfg = LowLevelConfig(total_steps=600, seed=1, learner=learner, eval_every=10_000, eval_episodes=4, checkpoint_every=10_000)
    _, buffer = run_toy(tmp_path, "dqn", cfg, num_envs=3, mode=mode)
    d, n = buffer._data, len(buffer)
    assert n >= 600
    size = 5
    for i in range(n):
        # a stored step moves the agent by one cell (the grid wraps); a reset in between would teleport it
        pos, nxt = d["obs"][i, :2] * size, d["next_obs"][i, :2] * size
        delta = np.abs(nxt - pos)
        assert np.minimum(delta, size - delta).sum() == pytest.approx(1.0, abs=1e-4)
        # the stored label is the label of next_obs: agent cell == proposition cell
        offsets = d["next_obs"][i, 2:].reshape(3, 2) * size
        on_prop = np.all(np.abs(offsets) < 0.5 + 1e-5, axis=1)
        np.testing.assert_array_equal(on_prop, d["label"][i])
        start, end = d["seg_start"][i], d["seg_end"][i]
        if i + 1 < end:  # consecutive steps of one segment chain up
            np.testing.assert_array_equal(d["next_obs"][i], d["obs"][i + 1])
        # only a segment's last step may end its goal (R != 0)
        r = buffer.reward_fn(d["label"][i][None], d["goal"][i][None])[0][0]
        assert r == 0 or i == end - 1, (i, start, end)


class _ForgetSpy:
    """A Double DQN learner that records which rows it is told to forget, and when."""

    def __init__(self, agent: object) -> None:
        self._agent, self.calls, self.steps = agent, [], 0

    def __getattr__(self, name: str) -> object:
        return getattr(self._agent, name)

    def act(self, obs, goal, *, explore, step, **kw):  # type: ignore[no-untyped-def]
        self.steps += 1
        return self._agent.act(obs, goal, explore=explore, step=step, **kw)

    def forget(self, rows) -> None:  # type: ignore[no-untyped-def]
        self.calls.append((self.steps, sorted(int(r) for r in rows)))
        self._agent.forget(rows)


class _DoneCounter(gym.vector.VectorWrapper):
    """Counts each sub-env's episode ends (terminations and truncations)."""

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        super().__init__(env)
        self.ends = np.zeros(env.num_envs, dtype=np.int64)

    def step(self, actions):  # type: ignore[no-untyped-def]
        out = self.env.step(actions)
        self.ends += out[2] | out[3]
        return out


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_the_collector_tells_the_learner_where_episodes_start_again(tmp_path: Path, mode: AutoresetMode) -> None:
    import dataclasses

    from toy_runs import DQN_TOY, LAYOUT, toy_vec

    from ltlx.agents.dqn import make_dqn
    from ltlx.agents.goal_samplers import SingleEdgeGoalSampler
    from ltlx.buffers.config import ReplayConfig
    from ltlx.buffers.replay import SegmentReplayBuffer
    from ltlx.taskgraph.goals import goal_reward
    from ltlx.train.lowlevel import train_lowlevel

    env = _DoneCounter(toy_vec("dqn", 3, mode))
    agent = _ForgetSpy(make_dqn((8,), LAYOUT.dim, 4, dataclasses.replace(DQN_TOY, loop_guard=True)))
    buffer = SegmentReplayBuffer(obs_shape=(8,), obs_dtype=np.float32, action_shape=(), action_dtype=np.int64, layout=LAYOUT,
                                 reward_fn=functools.partial(goal_reward, layout=LAYOUT), config=ReplayConfig(capacity=10_000), gamma=0.8)  # fmt: skip
    cfg = LowLevelConfig(total_steps=450, seed=0, learner=AgentConfig(learning_starts=10_000, num_threads=1), eval_every=10_000,
                         eval_episodes=3, checkpoint_every=10_000)  # fmt: skip
    train_lowlevel(env, agent, buffer, SingleEdgeGoalSampler(LAYOUT), cfg, run_dir=tmp_path / "run", eval_env=toy_vec("dqn", 3))  # type: ignore[arg-type]
    assert agent.calls[0] == (0, [0, 1, 2])  # the chunk's first reset, before any action
    single = [rows[0] for _, rows in agent.calls if len(rows) == 1]
    ends = env.ends.tolist()
    assert sum(ends) >= 6  # the toy grid's 50-step limit ends every sub-env's episode several times
    for i in range(3):  # every episode end is followed by a fresh start, the last one perhaps not yet
        assert ends[i] - 1 <= single.count(i) <= ends[i]
