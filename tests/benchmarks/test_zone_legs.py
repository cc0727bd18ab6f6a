"""benchmarks/zone_legs.py: every leg a ZoneEnv policy drives, how far its zone was and how long it took."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.eval.loaders import scripted_policy
from ltlx.taskgraph.goals import Goal
from tests.repo_scripts import load_script

legs = load_script("benchmarks/zone_legs.py")
COLOURS = frozenset({"J", "R", "W", "Y"})
TOP_SPEED_PER_STEP = 0.03
"""Metres per env step at ZoneEnv's top speed (1.5 m/s, 20 ms steps)."""


def test_a_leg_is_a_goal_that_asks_for_one_zone() -> None:
    assert legs.zone_of(Goal.of(reach={"J": True, "R": False}), COLOURS) == "J"
    assert legs.zone_of(Goal.of(reach={"R": False, "Y": True}, maintain={"J": False}), COLOURS) == "Y"
    assert legs.zone_of(Goal.of(reach={"R": False}, maintain={"W": True}), COLOURS) is None  # an exit
    assert legs.zone_of(Goal.of(maintain={"W": True}), COLOURS) is None  # a stay
    assert legs.zone_of(Goal.of(reach={"J": True, "W": True}), COLOURS) is None
    assert legs.zone_of(None, COLOURS) is None


@pytest.mark.spot
def test_the_oracle_drives_its_legs_no_faster_than_the_robot_can() -> None:
    suite = load_registry().suite("avoidance")
    suite = dataclasses.replace(suite, tasks=suite.tasks[:3])
    rows = legs.record(scripted_policy("oracle", suite.env), suite, episodes=1, num_envs=3, seed=0, env_kwargs={})
    assert rows and {r["suite"] for r in rows} == {"avoidance"} and {r["method"] for r in rows} == {"oracle"}
    assert {r["episode"] for r in rows} == {0, 1, 2}
    entered = [r for r in rows if r["entered"]]
    assert entered, rows
    for r in entered:
        # Physics: entering a zone needs at least the straight line to its edge, at top speed at most.
        assert r["path"] >= r["start_distance"] - 1e-6
        assert r["steps"] >= r["start_distance"] / TOP_SPEED_PER_STEP
        assert 0.0 < r["speed"] <= 1.5 + 1e-6
    # The last leg of each task ends with its episode, at the step the task was accepted: it counts as entered.
    last = {}
    for r in rows:
        last[r["episode"]] = r
    assert all(r["entered"] for r in last.values())
    # The avoidance tasks forbid zones, and the oracle steers round them.
    constrained = [r for r in rows if r["forbidden"]]
    assert constrained and all(r["violated"] == 0 and r["blocked"] in (0, 1) for r in constrained)
    assert all(set(r["forbidden"].split()) <= COLOURS - {r["zone"]} for r in constrained)


def test_the_summary_counts_far_legs_entered_slow_and_parked(tmp_path: Path) -> None:
    def row(method: str, distance: float, steps: int, entered: int, speed: float) -> dict[str, object]:
        return {"method": method, "suite": "s", "task": "t", "episode": 0, "leg": 0, "goal": "reach(J)", "zone": "J",
                "start_distance": distance, "steps": steps, "entered": entered, "path": speed * steps / 50, "speed": speed}  # fmt: skip

    rows = [
        row("ltlx", 1.0, 80, 1, 0.8), row("ltlx", 2.0, 240, 1, 0.6), row("ltlx", 3.0, 600, 0, 0.5),
        row("ltlx", 2.0, 100, 0, 0.1), row("ltlx", 0.2, 10, 1, 0.5),  # parked; then a leg from too near to count
        row("oracle", 1.0, 50, 1, 1.0),
    ]
    path = tmp_path / "legs.csv"
    legs.write_csv_atomic(path, legs.COLUMNS, rows)
    table = legs.summary(legs.read_rows([path])).splitlines()
    assert table[2] == "| ltlx | s | 4 | 2 | 100 | 0.70 | 1 | 1 |"  # steps per metre: median of 80 and 120
    assert table[3] == "| oracle | s | 1 | 1 | 50 | 1.00 | 0 | 0 |"


def test_the_task_table_sets_start_distance_detour_and_lost_steps_per_task(tmp_path: Path) -> None:
    def row(task: str, distance: float, steps: int, entered: int, path: float) -> dict[str, object]:
        return {"method": "ltlx", "suite": "s", "task": task, "episode": 0, "leg": 0, "goal": "reach(J)", "zone": "J",
                "start_distance": distance, "steps": steps, "entered": entered, "path": path, "speed": 1.0}  # fmt: skip

    rows = [
        row("GF J & GF R", 1.0, 90, 1, 2.0), row("GF J & GF R", 0.5, 50, 1, 1.0), row("GF J & GF R", 2.0, 300, 0, 5.0),
        row("FG (J | R)", 0.1, 20, 1, 0.5),  # too near for a detour; its pipe is escaped for Markdown
    ]
    path = tmp_path / "legs.csv"
    legs.write_csv_atomic(path, legs.COLUMNS, rows)
    table = legs.by_task(legs.read_rows([path])).splitlines()
    assert table[2] == "| ltlx | `GF J & GF R` | 3 | 2 | 1.00 | 70 | 2.00 | 300 |"  # detours 2.0 and 2.0
    assert table[3] == "| ltlx | `FG (J \\| R)` | 1 | 1 | 0.10 | 20 | – | 0 |"
    assert legs.main(["--summarise", str(path), "--by-task", "--out", str(tmp_path / "t.md")]) == 0
    assert table[2] in (tmp_path / "t.md").read_text()


def test_bad_input_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "eval.csv").write_text("method,seed,task,success\nltlx,0,a,1\n")
    assert legs.main(["--summarise", str(tmp_path / "eval.csv")]) == 2
    assert legs.main(["--method", "oracle", "--suite", "minigrid-unlock", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "not a zone_legs CSV" in err[0] and "ZoneEnv" in err[1]
    assert not (tmp_path / "x.csv").exists()


def _replay_run(tmp_path: Path, zones: dict[str, list[list[float]]], segments: list[tuple[Goal, list[str]]]) -> Path:
    """A run folder holding the `zones` config and a checkpoint whose replay holds `segments` (goal,
    labels), all collected at one observation: the robot at the origin facing +x among `zones`."""
    import functools

    import numpy as np
    import torch
    import yaml

    from ltlx.buffers.config import ReplayConfig
    from ltlx.buffers.replay import SegmentReplayBuffer
    from ltlx.config.strict import to_plain
    from ltlx.envs.zones.env import ZoneEnv
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace, goal_reward

    config = load_registry().experiment("zones")
    (tmp_path / "config.resolved.yaml").write_text(yaml.safe_dump(to_plain(config), sort_keys=False))
    env = ZoneEnv()
    obs, _ = env.reset(options={"robot_pos": [0.0, 0.0], "robot_yaw": 0.0, "zones": zones})
    props = env.propositions
    layout = GoalLayout(props, GoalSpace.FULL)
    buffer = SegmentReplayBuffer(obs_shape=obs.shape, obs_dtype=np.float32, action_shape=(2,), action_dtype=np.float32, layout=layout,
                                 reward_fn=functools.partial(goal_reward, layout=layout), config=ReplayConfig(capacity=64))  # fmt: skip
    for goal, labels in segments:
        rows = np.array([[p in lab for p in props] for lab in labels], dtype=bool)
        n = len(labels)
        buffer.add_segment(obs=np.repeat(obs[None], n, 0), actions=np.zeros((n, 2), np.float32), next_obs=np.repeat(obs[None], n, 0),
                           labels=rows, start_label=np.zeros(len(props), bool), goal=layout.encode(goal), env_terminated=False)  # fmt: skip
    torch.save({"buffer": buffer.state_dict()}, tmp_path / "checkpoint.pt")
    return tmp_path


def test_replay_legs_read_what_training_practised_from_the_checkpoint(tmp_path: Path) -> None:
    zones = {"J": [[1.5, 0.0], [-2.0, -2.0]], "R": [[0.0, 1.5], [-2.0, 2.0]], "W": [[0.0, -1.5], [2.0, 2.0]], "Y": [[-1.5, 0.0], [2.0, -2.0]]}
    run = _replay_run(tmp_path, zones, [
        (Goal.of(reach={"J": True, "R": False}), ["", "", "J"]),  # J 1.5 m ahead: 1.25 m to its edge; entered
        (Goal.of(maintain={"W": True}), ["", ""]),  # a stay: no leg
        (Goal.of(reach={"Y": True}, maintain={"J": False}), ["", "", "", ""]),  # not entered
    ])  # fmt: skip

    rows = legs.replay_legs(run)
    assert [(r["zone"], r["entered"], r["steps"], r["episode"]) for r in rows] == [("J", 1, 3, 0), ("Y", 0, 4, 5)]
    assert rows[0]["start_distance"] == pytest.approx(1.5 - 0.25, abs=0.02)  # decoded from the lidar
    assert legs.replay_legs(run, after=1) == rows[1:] and legs.replay_legs(run, before=5) == rows[:1]
    table = legs.by_distance(rows).splitlines()
    assert table[2].endswith("| 0/0 | 0/0 | 1/2 | 0/0 | 0/0 | 0/0 |")
    # Only the second leg forbids a zone, and J lies behind the robot, off the line to Y.
    assert [(r["forbidden"], r["blocked"], r["violated"]) for r in rows] == [("", "", ""), ("J", 0, 0)]


def test_replay_legs_tell_a_forbidden_zone_on_the_line_from_one_beside_it(tmp_path: Path) -> None:
    # R sits halfway along the line to J; W is 1.5 m to the side of it.
    zones = {"J": [[1.6, 0.0], [-2.0, -2.0]], "R": [[0.8, 0.05], [-2.0, 2.0]], "W": [[0.0, -1.5], [2.0, 2.0]], "Y": [[-1.5, 0.0], [2.0, -2.0]]}
    run = _replay_run(tmp_path, zones, [
        (Goal.of(reach={"J": True}, maintain={"R": False}), ["", "R", "J"]),  # drove straight through R
        (Goal.of(reach={"J": True}, maintain={"W": False, "Y": False}), ["", "", "J"]),
        (Goal.of(reach={"J": True}, maintain={"R": False}), ["", "", "", "J"]),  # went round R
    ])  # fmt: skip

    rows = legs.replay_legs(run)
    assert [(r["forbidden"], r["blocked"], r["violated"], r["entered"]) for r in rows] == [
        ("R", 1, 1, 1), ("W Y", 0, 0, 1), ("R", 1, 0, 1),
    ]  # fmt: skip
    table = legs.by_constraint(rows).splitlines()
    assert table[2] == f"| training ({run.name}) | replay | 3 | 2 (67%) | 1.00 | 0.50 | 1.00 | 0.00 |"
    # Leg CSVs written before the constraint columns existed still summarise, without that table.
    old = [{k: v for k, v in r.items() if k in legs.COLUMNS} for r in rows]
    assert legs.by_constraint(old) == "" and "forbidding" not in legs.tables(old)


def test_chance_puts_a_forbidden_zone_on_the_line_in_a_few_start_states() -> None:
    rate = legs.chance_on_the_line(300)
    assert 0.0 < rate < 0.1 and rate == legs.chance_on_the_line(300)  # rare, and the same draws every time
