"""Evaluating infinite-horizon tasks: episodes run to the horizon, accepting visits and rejecting
sinks are counted, and the CSV gains two columns after the unchanged co-safe ones."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ltlx.automaton.runs import AcceptingRuns
from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.eval.aggregate import compare_table, summary_table
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.results_csv import (
    ALL_COLUMNS,
    COLUMNS,
    INFINITE_COLUMNS,
    EpisodeRow,
    EvalCsvError,
    EvalCsvWriter,
    read_eval_csv,
    read_eval_csvs,
)
from ltlx.taskgraph.compile import compile_formula

pytestmark = pytest.mark.spot
ROOT = Path(__file__).resolve().parents[2]
COMMITTED_COSAFE_CSV = ROOT / "results" / "references" / "zones" / "avoidance-oracle.csv"
TOY_PROPS = ("a", "b", "c")
TOY_HORIZON = 50  # ltlx/Toy-v0's time limit


class Walker:
    """A scripted toy-grid policy: walks to its targets in turn, round and round (greedy moves
    along the symbolic offsets), and records every label it is given."""

    method, env_step, seed, run = "walker", 0, 0, "walker"

    def __init__(self, targets: tuple[str, ...]) -> None:
        self.targets = targets
        self.next: dict[int, int] = {}
        self.labels: dict[int, list[set[str]]] = {}

    def _see(self, i: int, label: np.ndarray) -> None:
        true = {p for p, on in zip(TOY_PROPS, label, strict=True) if on}
        self.labels[i].append(true)
        if self.targets[self.next[i]] in true:
            self.next[i] = (self.next[i] + 1) % len(self.targets)

    def reset(self, i: int, compiled, obs_i: np.ndarray, label_i: np.ndarray) -> None:  # noqa: ANN001
        self.next[i], self.labels[i] = 0, []
        self._see(i, label_i)
        self.fresh = {i} | getattr(self, "fresh", set())

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = np.zeros(len(obs), dtype=np.int64)
        for i in self.next:
            if i in self.fresh:
                self.fresh.discard(i)
            else:
                self._see(i, labels[i])
            k = TOY_PROPS.index(self.targets[self.next[i]])
            dx, dy = obs[i][2 + 2 * k], obs[i][3 + 2 * k]
            actions[i] = (0 if dx > 0 else 2) if abs(dx) >= abs(dy) else (1 if dy > 0 else 3)
        return actions


def toy_suite(*formulas: str, first_layout: int = 10) -> TaskSuite:
    tasks = tuple(SuiteTask(name=f"t{k}", formula=f, layout_seed=first_layout + k) for k, f in enumerate(formulas))
    return TaskSuite(name="toy-infinite", description="", env="toy", gamma=0.99, tasks=tasks)


def rollout(walker: Walker, layout_seed: int, steps: int) -> list[set[str]]:
    """The labels of a walker's episode on one toy env, the first state's included."""
    import gymnasium as gym

    import ltlx.envs.registry  # noqa: F401  (registers the ids)

    env = gym.make("ltlx/Toy-v0")
    obs, info = env.reset(seed=layout_seed)
    walker.reset(0, None, obs, np.array([p in info["label"] for p in TOY_PROPS]))
    for _ in range(steps):
        action = walker.act(obs[None], np.zeros((1, 3), dtype=bool))[0]
        obs, _, _, _, info = env.step(action)
        walker._see(0, np.array([p in info["label"] for p in TOY_PROPS]))
        walker.fresh.add(0)  # the label is recorded here, not by act()
    env.close()
    return walker.labels[0]


def test_patrol_runs_to_the_horizon_and_counts_visits_like_the_automaton() -> None:
    (row,) = evaluate_suite(Walker(("a", "b")), toy_suite("GF a & GF b"), episodes=1, seed=0, num_envs=1)
    assert row.steps == TOY_HORIZON and not row.violation and row.rejecting_sink is False
    runs = AcceptingRuns(compile_formula("GF a & GF b", infinite=True).automaton)
    trace = rollout(Walker(("a", "b")), 10, TOY_HORIZON)
    assert len(trace) == TOY_HORIZON + 1  # the first state's label and one per step
    runs.start(trace[0])
    for label in trace[1:]:
        runs.step(label)
    assert row.accepting_visits == runs.visits >= 3 and row.success


def test_rejecting_sink_ends_the_episode_and_keeps_its_visits() -> None:
    # The walker goes to a, then to c: G !c is broken there, after one visit of a (layout 12).
    (row,) = evaluate_suite(Walker(("a", "c")), toy_suite("GF a & G !c", first_layout=12), episodes=1, seed=0, num_envs=1)
    assert row.violation and row.rejecting_sink is True and not row.success
    assert row.steps < TOY_HORIZON and row.accepting_visits >= 1
    assert row.discounted_return == pytest.approx(-(0.99 ** (row.steps - 1)))


def test_co_safe_and_infinite_tasks_in_one_suite() -> None:
    rows = evaluate_suite(Walker(("a", "b")), toy_suite("F(a & F b)", "FG b"), episodes=2, seed=0, num_envs=2)
    cosafe, stay = rows
    assert cosafe.success and cosafe.accepting_visits is None and cosafe.rejecting_sink is None and not cosafe.infinite
    assert stay.infinite and stay.steps == TOY_HORIZON and stay.accepting_visits >= 1  # the walker passes b, once at least


def _row(episode: int, visits: int | None = None, sink: bool | None = None) -> EpisodeRow:
    return EpisodeRow("r", "m", 0, 0, "s", "t", 1, episode, visits is not None and visits > 0, bool(sink), 10, 0.5 if visits else 0.0, visits, sink)


def test_columns_are_the_committed_co_safe_header_plus_two(tmp_path: Path) -> None:
    committed = COMMITTED_COSAFE_CSV.read_text().splitlines()[0]
    assert committed == ",".join(COLUMNS)
    path = tmp_path / "e.csv"
    with EvalCsvWriter(path) as w:
        w.append(_row(0, visits=4, sink=False))
    assert path.read_text().splitlines()[0] == committed + ",accepting_visits,rejecting_sink"
    assert ALL_COLUMNS == (*COLUMNS, *INFINITE_COLUMNS)


def test_a_co_safe_file_keeps_its_twelve_columns_until_an_infinite_row_arrives(tmp_path: Path) -> None:
    path = tmp_path / "e.csv"
    with EvalCsvWriter(path) as w:
        w.append(_row(0))
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert list(read_eval_csv(path).columns) == list(COLUMNS)
    with EvalCsvWriter(path) as w:
        assert w.append(_row(1, visits=7, sink=True)) and not w.append(_row(0))  # resume: row 0 is already there
    lines = list(csv.reader(path.read_text().splitlines()))
    assert lines[0] == list(ALL_COLUMNS) and lines[1][-2:] == ["", ""] and lines[2][-2:] == ["7", "1"]
    assert lines[1][: len(COLUMNS)] == _row(0).to_record()  # the co-safe row's cells are unchanged
    df = read_eval_csv(path)
    assert pd.isna(df["accepting_visits"][0]) and df["accepting_visits"][1] == 7 and df["rejecting_sink"][1] == 1


def test_infinite_cells_are_checked(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    good = ",".join(_row(0, visits=3, sink=False).to_record())
    path.write_text(",".join(ALL_COLUMNS) + "\n" + good.rsplit(",", 2)[0] + ",many,0\n")
    with pytest.raises(EvalCsvError, match="accepting_visits"):
        read_eval_csv(path)
    path.write_text(",".join(ALL_COLUMNS) + "\n" + good.rsplit(",", 1)[0] + ",2\n")
    with pytest.raises(EvalCsvError, match="rejecting_sink"):
        read_eval_csv(path)
    with pytest.raises(ValueError, match="accepting_visits and rejecting_sink columns"):
        _row(0, visits=1, sink=False).to_record(COLUMNS)


def test_mixed_files_read_together_and_summaries_gain_visits(tmp_path: Path) -> None:
    cosafe, infinite = tmp_path / "c.csv", tmp_path / "i.csv"
    with EvalCsvWriter(cosafe) as w:
        w.append(EpisodeRow("c", "m", 0, 0, "s", "co", 1, 0, True, False, 10, 0.9))
    with EvalCsvWriter(infinite) as w:
        for e, v in enumerate((2, 4, 6)):
            w.append(EpisodeRow("i", "m", 0, 0, "s", "inf", 1, e, True, False, 10, 0.1, v, False))
    df = read_eval_csvs([cosafe, infinite])
    assert list(df.columns) == list(ALL_COLUMNS) and pd.isna(df["accepting_visits"][0])
    table = summary_table(df).set_index("task")
    assert table.loc["inf", "accepting_visits"] == 4.0 and table.loc["inf", "visits_low"] < 4.0 < table.loc["inf", "visits_high"]
    assert math.isnan(table.loc["co", "accepting_visits"])
    assert "accepting_visits" not in summary_table(read_eval_csvs([cosafe])).columns
    compared = compare_table(read_eval_csvs([infinite]))
    assert compared["accepting_visits"].iloc[0] == 4.0 and "accepting_visits" not in compare_table(read_eval_csvs([cosafe])).columns
