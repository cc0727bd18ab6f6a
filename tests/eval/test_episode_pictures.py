"""Pictures of ZoneEnv evaluation episodes: the path recorded is the path driven, cut by goal,
drawn for the episodes that did not succeed (or for all), and `ltlx eval --draw` writes them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ltlx.cli.app import main
from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.eval.episode_pictures import ZonePathPictures, can_draw, episode_outcome
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.loaders import scripted_policy
from tests.cli.eval_registry import private_registry

PNG = b"\x89PNG\r\n\x1a\n"


def _suite(formula: str, seeds: list[int]) -> TaskSuite:
    tasks = tuple(SuiteTask(name=f"t{s}", formula=formula, layout_seed=s) for s in seeds)
    return TaskSuite(name="unit", description="", env="zones", gamma=0.998, tasks=tasks)


class _Recording(ZonePathPictures):
    """Keeps each finished episode's trace (and the env's positions it saw) for the assertions."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.finished: dict[int, object] = {}
        self.seen: dict[int, list[np.ndarray]] = {}

    def began(self, i, episode, formula, env) -> None:
        super().began(i, episode, formula, env)
        self.seen[i] = [env.robot_pos[i]]

    def stepped(self, env) -> None:
        super().stepped(env)
        for i in self._traces:
            self.seen[i].append(env.robot_pos[i])

    def ended(self, i, row) -> None:
        self.finished[row.episode] = (self._traces[i], self.seen.pop(i))
        super().ended(i, row)


def test_the_oracle_s_paths_are_recorded_step_by_step_and_only_failures_drawn(tmp_path: Path) -> None:
    suite = _suite("F J & F Y", [11, 12, 13])
    oracle = scripted_policy("oracle", "zones", {}, 0)
    pictures = _Recording(tmp_path / "failed", oracle)
    # 150 steps: enough to reach both zones on one of the three layouts, too few on the others.
    rows = evaluate_suite(oracle, suite, episodes=3, seed=0, num_envs=2, max_steps=150, observer=pictures)
    assert 0 < sum(r.success for r in rows) < len(rows)
    for row in rows:
        trace, seen = pictures.finished[row.episode]
        assert len(trace.points) == row.steps + 1 == len(seen)
        np.testing.assert_array_equal(np.asarray(trace.points), np.asarray(seen))
        assert len(trace.goals) == row.steps and all(g.startswith("reach(") for g in trace.goals)
        legs = trace.legs()
        assert sum(len(p) - 1 for _, p in legs) == row.steps  # consecutive legs share an end point
        for (_, a), (_, b) in zip(legs, legs[1:]):
            np.testing.assert_array_equal(a[-1], b[0])
    failed = sorted(f"t{suite.tasks[r.episode].layout_seed}-ep{r.episode:04d}-{episode_outcome(r)}.png" for r in rows if not r.success)
    assert failed and sorted(p.name for p in pictures.written) == failed
    assert sorted(p.name for p in (tmp_path / "failed").iterdir()) == failed
    assert all(p.read_bytes().startswith(PNG) for p in pictures.written)


def test_every_episode_is_drawn_when_asked_and_successes_are_named_so(tmp_path: Path) -> None:
    suite = _suite("F J", [21, 22])
    oracle = scripted_policy("oracle", "zones", {}, 0)
    quiet = ZonePathPictures(tmp_path / "quiet", oracle)
    rows = evaluate_suite(oracle, suite, episodes=2, seed=0, num_envs=2, observer=quiet)
    assert all(r.success for r in rows) and quiet.written == [] and not (tmp_path / "quiet").exists()
    every = ZonePathPictures(tmp_path / "all", scripted_policy("oracle", "zones", {}, 0), every=True)
    evaluate_suite(every.policy, suite, episodes=2, seed=0, num_envs=2, observer=every)
    assert sorted(p.name for p in every.written) == ["t21-ep0000-success.png", "t22-ep0001-success.png"]


def test_only_zone_envs_are_drawable() -> None:
    assert can_draw("zones") and can_draw("zones-deepltl")
    assert not can_draw("toy") and not can_draw("minigrid") and not can_draw("no-such-env")


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    return private_registry(tmp_path, monkeypatch)


def test_eval_draw_writes_a_picture_per_failed_episode(registry: Path, tmp_path: Path, capsys) -> None:
    args = ["eval", "--tasks", "deepltl-finite", "--method", "random", "--episodes", "1", "--max-steps", "5", "--out", "r.csv"]
    assert main([*args, "--draw", "pics"]) == 0
    err = capsys.readouterr().err
    pictures = sorted((tmp_path / "pics").iterdir())
    # Five random steps solve none of DeepLTL's six tasks, so every episode of the suite is drawn.
    rows = (tmp_path / "r.csv").read_text().splitlines()[1:]
    assert len(pictures) == len(rows) == 6 and f"drew {len(rows)} episodes in pics" in err
    assert all(p.name.endswith("-timeout.png") and p.read_bytes().startswith(PNG) for p in pictures)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tasks", "toy", "--method", "random", "--draw", "d"], "--draw draws ZoneEnv episodes; suite 'toy' runs on 'toy'"),
        (["--tasks", "avoidance", "--method", "random", "--draw-all"], "--draw-all needs --draw DIR"),
        (["--compare", "x.csv", "--draw", "d"], "--draw is for evaluations"),
    ],
)
def test_eval_draw_refuses_what_it_cannot_draw(registry: Path, capsys, args: list[str], message: str) -> None:
    assert main(["eval", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
