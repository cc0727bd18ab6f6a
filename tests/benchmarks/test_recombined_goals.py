"""benchmarks/recombined_goals.py: when recombined goals entered tracking, and their counts later."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tests.repo_scripts import load_script

recombined_goals = load_script("benchmarks/recombined_goals.py")

FIELDS = ("step", "goal", "recombined", "count", "pursuits", "success_rate")
ROWS = [
    (10, "reach(a)", 0, 5, 3, "0.5"),
    (10, "reach(a & b)", 1, 0, 0, "nan"),
    (20, "reach(a)", 0, 9, 4, "0.75"),
    (20, "reach(a & b)", 1, 1500, 30, "0.9"),
    (20, "reach(a & c)", 1, 2, 1, "0.0"),
]


def _run(tmp_path: Path) -> Path:
    run = tmp_path / "run_a"
    run.mkdir()
    with (run / "goals.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        w.writerows(ROWS)
    return run


def test_recombined_goals_keep_the_step_they_entered_at(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = recombined_goals.read(_run(tmp_path))
    goals = recombined_goals.recombined_goals(rows)
    assert [(g.goal, g.added_at, g.count) for g in goals] == [("reach(a & b)", 10, 1500), ("reach(a & c)", 20, 2)]
    assert recombined_goals.summary(goals) == "2 recombined goals at step 20; entered: 1 at 10, 1 at 20; common (N >= 1,000): 1"
    early = recombined_goals.recombined_goals(rows, at=15)  # the last logged step at or before 15
    assert [(g.goal, g.step, g.count) for g in early] == [("reach(a & b)", 10, 0)]
    assert recombined_goals.main([str(tmp_path / "run_a"), "--out", str(tmp_path / "out")]) == 0
    with (tmp_path / "out" / "recombined_goals_run_a.csv").open() as f:
        written = list(csv.DictReader(f))
    assert [r["goal"] for r in written] == ["reach(a & b)", "reach(a & c)"] and written[0]["added_at"] == "10"


def test_a_folder_without_goals_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert recombined_goals.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "no goals.csv" in err and err.count("\n") == 1
