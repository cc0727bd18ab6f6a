"""benchmarks/hypothesis_time.py: pursued hypotheses' env steps by template family and outcome."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tests.repo_scripts import load_script

hypothesis_time = load_script("benchmarks/hypothesis_time.py")

FIELDS = ("step_resolved", "id", "formula", "template", "pursued", "outcome", "satisfied", "steps", "replans")


def _run(tmp_path: Path, rows: list[tuple[str, str, str, str, str, int, int]]) -> Path:
    run = tmp_path / "run_a"
    run.mkdir()
    with (run / "hypotheses.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for k, row in enumerate(rows):
            w.writerow([100 * k, k, *row])
    return run


ROWS = [
    ("F(a & (a U b))", "hold-2", "1", "time_limit", "0", 250, 15),
    ("F(a & (a U (b & (b U c))))", "hold-3+preconditions", "1", "time_limit", "0", 150, 5),
    ("F(a & F(b))", "sequence-2", "1", "accepted", "1", 100, 0),
    ("F(!a & F(b))", "sequence-2", "1", "accepted", "1", 0, 0),
    ("F(c)", "sequence-1", "0", "unpicked", "0", 0, 0),
]


def test_steps_are_shared_out_by_family_and_outcome(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    table = hypothesis_time.family_time(hypothesis_time.read(_run(tmp_path, ROWS)))
    assert [(t.family, t.outcome, t.hypotheses, t.steps) for t in table] == [("hold", "time_limit", 2, 400), ("sequence", "accepted", 2, 100)]
    assert table[0].share == pytest.approx(0.8) and table[0].mean_replans == pytest.approx(10.0)
    assert hypothesis_time.main(["--runs", str(tmp_path / "run_a"), "--mention", "a", "b", "--out", str(tmp_path / "out")]) == 0
    # "!a & F(b)" does not name a positively; the unpursued row is not counted
    assert "naming a & b: 3 pursued, 1 satisfied" in capsys.readouterr().out
    with (tmp_path / "out" / "hypothesis_time_run_a.csv").open() as f:
        written = list(csv.DictReader(f))
    assert [r["family"] for r in written] == ["hold", "sequence"] and written[0]["share"] == "0.8000"


def test_after_keeps_the_hypotheses_resolved_past_a_step(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _run(tmp_path, ROWS)  # resolved at steps 0, 100, 200, ...
    later = hypothesis_time.resolved_after(hypothesis_time.read(run), 100)
    assert [r["id"] for r in later] == ["2", "3", "4"]
    assert hypothesis_time.main(["--runs", str(run), "--after", "100", "--mention", "a", "b"]) == 0
    out = capsys.readouterr().out
    assert "run_a: 2 pursued hypotheses" in out and "naming a & b: 1 pursued, 1 satisfied" in out


def test_negated_and_longer_names_do_not_count_as_mentions() -> None:
    assert hypothesis_time.mentions("F(holding_key & F(door))", ["holding_key", "door"])
    assert not hypothesis_time.mentions("F(!holding_key & F(door))", ["holding_key"])
    assert not hypothesis_time.mentions("F(holding_key_2)", ["holding_key"])


def test_a_folder_without_hypotheses_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert hypothesis_time.main(["--runs", str(tmp_path)]) == 2
    assert "no hypotheses.csv" in capsys.readouterr().err
