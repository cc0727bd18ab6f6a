"""The explorer's training loop on the toy grid: outputs, behaviour, exact resume, and (slow) end to end."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from ltlx.config.registry import load_registry
from ltlx.explorer.policy import load_task_policy
from ltlx.taskgraph.compile import compile_formula
from ltlx.train.explore import GOALS_NAME, HYPOTHESES_NAME, METRICS_NAME, run_policy_episodes, train_explorer

pytestmark = pytest.mark.spot
PROPS = ("a", "b", "c")
# Sequencing with avoidance, none of them a template the explorer fills (held out).
HELD_OUT = ["!c U (a & (!c U b))", "!a U (b & (!a U c))", "!b U (c & (!b U a))", "!c U (b & F a)", "!a U c",
            "!b U (a & (!c U b))", "!a U (c & (!a U b))", "!b U (c & F a)"]  # fmt: skip


def toy(*overrides: str):  # noqa: ANN201
    return load_registry().experiment("toy", list(overrides))


SHORT = ("total_steps=2400", "checkpoint_every=1200", "explorer.log_every=400", "explorer.refresh_every=400",
         "explorer.lspi.warmup=400", "explorer.lspi.every=800", "agent.learning_starts=200", "env.num_envs=4")  # fmt: skip


def _steady(path: Path) -> pd.DataFrame:
    df = pd.read_csv(path)
    return df[[c for c in df.columns if not c.startswith("time/")]]


def test_a_short_run_writes_its_logs_and_judges_goals(tmp_path: Path) -> None:
    evaluated: list[int] = []
    result = train_explorer(toy(*SHORT, "eval_every=1200"), run_dir=tmp_path, evaluator=lambda step, policy: evaluated.append(step))
    assert result.finished and result.steps >= 2400 and evaluated == [0, 1200, 2400]
    m = pd.read_csv(tmp_path / METRICS_NAME)
    assert list(m["step"])[:2] == [0, 400] and m["step"].iloc[-1] == result.steps
    assert m["losses/td"].iloc[1:].notna().all() and (m["explorer/hypotheses_sampled"].diff().iloc[1:] >= 0).all()
    assert m["time/env_s"].iloc[-1] > 0 and m["time/lspi_s"].iloc[-1] > 0
    h = pd.read_csv(tmp_path / HYPOTHESES_NAME)
    assert {"formula", "template", "nodes", "edges", "pursued", "outcome", "satisfied"} <= set(h.columns)
    assert h["id"].is_unique and (h["pursued"] == 1).sum() > 10
    assert set(h["outcome"]) <= {"accepted", "violated", "no_plan", "time_limit", "unpicked", "interrupted", "queued", "env_terminated"}
    assert (h.loc[h["outcome"] == "accepted", "satisfied"] == 1).all()
    g = pd.read_csv(tmp_path / GOALS_NAME)
    last = g[g["step"] == g["step"].max()].set_index("goal")
    # Every proposition was visited; "not in a" holds almost everywhere, whatever the agent does.
    assert (last.loc[["reach(a)", "reach(b)", "reach(c)"], "observed"] == 1).all()
    assert (last.loc[["reach(!a)", "reach(!b)", "reach(!c)"], "passive"] == 1).all()
    assert (last.loc[["reach(!a)", "reach(!b)", "reach(!c)"], "controllable"] == 0).all()
    assert (last.loc[["reach(a)", "reach(b)", "reach(c)"], "plausible"] == 1).all()
    policy = load_task_policy(tmp_path)
    env = gym.make_vec("ltlx/Toy-v0", num_envs=4)
    outcomes = run_policy_episodes(env, policy, [compile_formula(f, propositions=PROPS) for f in HELD_OUT[:4]],
                                   propositions=PROPS, seeds=[5, 6, 7, 8], max_steps=50)  # fmt: skip
    assert len(outcomes) == 4 and set(outcomes) <= {"accepted", "violated", "no_plan", "timeout"}


# from-state novelty draws every task's hypotheses, and the label-count ε floor every exploring
# action's ε, from counts the checkpoint must carry; label-rarity minibatches from a census of the
# stored labels that loading rebuilds
@pytest.mark.parametrize("overrides", [(), ("explorer.novelty=from-state",), ("explorer.label_count_epsilon=1.0",),
                                       ("agent.replay.label_rarity=0.5",)],
                         ids=["global", "from-state", "label-count-epsilon", "label-rarity"])  # fmt: skip
def test_killed_then_resumed_run_repeats_the_uninterrupted_one(tmp_path: Path, overrides: tuple[str, ...]) -> None:
    cfg = toy(*SHORT, *overrides)
    train_explorer(cfg, run_dir=tmp_path / "straight")

    class Crash(Exception):
        pass

    def crash(step: int, status: object) -> None:
        if step >= 1900:  # mid-chunk 2: rows at 1600 are already written after the checkpoint at 1200
            raise Crash

    with pytest.raises(Crash):
        train_explorer(cfg, run_dir=tmp_path / "killed", progress=crash)
    assert len(pd.read_csv(tmp_path / "killed" / METRICS_NAME)) == 5  # 0, 400, ..., 1600
    train_explorer(cfg, run_dir=tmp_path / "killed", resume=True)
    for name in (METRICS_NAME, HYPOTHESES_NAME, GOALS_NAME):
        pd.testing.assert_frame_equal(_steady(tmp_path / "straight" / name), _steady(tmp_path / "killed" / name))


def test_stop_after_a_chunk_and_resume(tmp_path: Path) -> None:
    cfg = toy(*SHORT)
    first = train_explorer(cfg, run_dir=tmp_path, stop_after_chunks=1)
    assert not first.finished and first.steps == 1200
    second = train_explorer(cfg, run_dir=tmp_path, resume=True)
    assert second.finished and second.steps == 2400
    m = pd.read_csv(tmp_path / METRICS_NAME)
    assert list(m["step"]) == [0, 400, 800, 1200, 1600, 2000, 2400]


@pytest.mark.slow
def test_trained_agent_satisfies_held_out_avoidance_formulas(tmp_path: Path) -> None:
    train_explorer(toy("total_steps=30000", "checkpoint_every=30000", "agent.updates_per_step=1.0"), run_dir=tmp_path)
    policy = load_task_policy(tmp_path)
    env = gym.make_vec("ltlx/Toy-v0", num_envs=8)
    tasks = [compile_formula(f, propositions=PROPS) for f in HELD_OUT] * 5
    outcomes = run_policy_episodes(env, policy, tasks, propositions=PROPS, seeds=list(range(1000, 1040)), max_steps=50)
    assert np.mean([o == "accepted" for o in outcomes]) >= 0.9


@pytest.mark.slow
def test_continuous_explorer_with_the_zoneenv_recipe_resumes_exactly(tmp_path: Path) -> None:
    """Colored noise and n-step returns in the explorer's own loop (SAC on the continuous toy grid)."""
    cfg = toy(*SHORT, "env.name=toy-continuous", "eval_suite=toy-continuous", "agent.action_noise_beta=1.0", "agent.action_noise_length=64",
              "agent.replay.n_step=5", "agent.sac.backup_entropy=false", "agent.sac.hidden=[64, 64]", "agent.batch_size=64")  # fmt: skip
    train_explorer(cfg, run_dir=tmp_path / "straight")
    first = train_explorer(cfg, run_dir=tmp_path / "resumed", stop_after_chunks=1)
    assert not first.finished
    train_explorer(cfg, run_dir=tmp_path / "resumed", resume=True)
    for name in (METRICS_NAME, HYPOTHESES_NAME, GOALS_NAME):
        pd.testing.assert_frame_equal(_steady(tmp_path / "straight" / name), _steady(tmp_path / "resumed" / name))


def _pair_trained_toy(*overrides: str):  # noqa: ANN202
    return toy("total_steps=2400", "checkpoint_every=2400", "explorer.log_every=400", "explorer.refresh_every=400",
               "explorer.lspi.warmup=400", "explorer.lspi.every=800", "agent.learning_starts=200", "env.num_envs=4",
               "env.name=toy-continuous", "eval_suite=toy-continuous", "agent.sac.hidden=[32, 32]", "agent.batch_size=64",
               "agent.sac.next_goal_share=0.5", *overrides)  # fmt: skip


def test_a_run_whose_learner_reads_the_next_goal_saves_a_policy_that_is_handed_it(tmp_path: Path) -> None:
    result = train_explorer(_pair_trained_toy("explorer.next_goal=true"), run_dir=tmp_path)
    assert result.finished
    m = pd.read_csv(tmp_path / METRICS_NAME)
    assert m["losses/critic"].iloc[1:].notna().all()
    policy = load_task_policy(tmp_path)
    assert policy.agent.reads_next_goal
    env = gym.make_vec("ltlx/ToyContinuous-v0", num_envs=2)
    formulas = [compile_formula("F(a & F b)", propositions=PROPS), compile_formula("F c", propositions=PROPS)]
    run_policy_episodes(env, policy, formulas, propositions=PROPS, seeds=[5, 6], max_steps=1)
    env.close()
    sequence, single = policy.envs[0], policy.envs[1]
    assert len(sequence.pursuit.plan.steps) == 2 and sequence.pursuit.position == 0
    expected = policy.explorer.next_policy_goal(sequence.pursuit, sequence.last, sequence.last.goal, sequence.label, sequence.weigh)
    assert expected is not None
    np.testing.assert_array_equal(sequence.next_vec, policy.layout.encode(expected))
    assert single.next_vec is None  # F c: one edge, nothing after it


def test_the_pair_target_alone_still_draws_next_goals_in_the_replay() -> None:
    """explorer.next_goal false (the default) in training: the pursuit hands none
    (tests/explorer/test_next_goal.py), while the learner still reads pairs and its buffer still draws them."""
    from ltlx.train.explore import build_components

    config = _pair_trained_toy()
    assert not config.explorer.next_goal
    parts = build_components(config)
    parts.env.close()
    assert parts.agent.reads_next_goal and parts.buffer.next_goal_share == 0.5
    off = build_components(toy("env.name=toy-continuous", "eval_suite=toy-continuous", "agent.sac.hidden=[32, 32]"))
    off.env.close()
    assert not off.agent.reads_next_goal and off.buffer.next_goal_share == 0.0


def test_colored_noise_is_refused_for_discrete_actions() -> None:
    from ltlx.train.explore import ConfigMismatch, build_components

    with pytest.raises(ConfigMismatch, match="continuous actions"):
        build_components(toy("agent.action_noise_beta=1.0"))


def test_the_label_count_floor_reaches_the_learner_and_falls_with_visits(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ltlx.agents.dqn import DQNAgent

    floors: list[np.ndarray] = []
    act = DQNAgent.act

    def recording_act(self, obs, goal, *, explore, step, epsilon_floor=None):  # type: ignore[no-untyped-def]
        if explore:
            floors.append(epsilon_floor)
        return act(self, obs, goal, explore=explore, step=step, epsilon_floor=epsilon_floor)

    monkeypatch.setattr(DQNAgent, "act", recording_act)
    train_explorer(toy("total_steps=800", "checkpoint_every=800", "env.num_envs=4", "explorer.label_count_epsilon=0.5"), run_dir=tmp_path)
    assert floors and all(f is not None and f.shape == (4,) for f in floors)
    # at the start each label has been seen once per sub-env that starts in it: N = (0.5 / floor)² in 1..4
    visits = (0.5 / floors[0]) ** 2
    assert np.allclose(visits, np.round(visits)) and set(np.round(visits).astype(int)) <= {1, 2, 3, 4}
    # the most visited label's floor has fallen to 0.5 / √N
    assert min(float(f.min()) for f in floors[-50:]) < 0.05
