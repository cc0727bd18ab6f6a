"""benchmarks/critic_calibration.py: a trained run's goal values along its own evaluation episodes,
against the discounted outcome of each goal segment that followed."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli.toy_run import train_tiny_toy
from tests.repo_scripts import load_script

calibration = load_script("benchmarks/critic_calibration.py")


def test_steps_to_go_fall_into_half_open_bands() -> None:
    assert [calibration.band_of(k) for k in (1, 19, 20, 199, 200, 5000)] == ["1–20", "1–20", "20–50", "100–200", "≥ 200", "≥ 200"]
    with pytest.raises(ValueError):
        calibration.band_of(0)


def test_the_realised_value_is_the_outcome_discounted_by_the_steps_to_go() -> None:
    samples = [(0.5, 1, 1), (0.2, 2, 1), (0.1, 25, -1), (0.3, 3, 0)]
    rows = calibration.table_rows(samples, 0.9, "run", "suite")
    by_key = {(r["steps_to_go"], r["outcome"]): r for r in rows}
    assert set(by_key) == {("1–20", "reached"), ("20–50", "violated"), ("1–20", "moved on / ended")}
    reached = by_key[("1–20", "reached")]
    assert reached["steps"] == 2 and reached["mean_value"] == pytest.approx(0.35)
    assert reached["mean_realised"] == pytest.approx((0.9 + 0.81) / 2, abs=1e-4)
    assert by_key[("20–50", "violated")]["mean_realised"] == pytest.approx(-(0.9**25), abs=1e-4)
    assert by_key[("1–20", "moved on / ended")]["mean_realised"] == 0.0
    assert [r["steps_to_go"] for r in rows] == ["1–20", "1–20", "20–50"]  # bands in order, outcomes within


def test_a_trained_run_s_segments_end_as_its_goals_do(tmp_path: Path) -> None:
    run = train_tiny_toy(tmp_path / "run")
    rows = calibration.record(run, "toy", episodes=2, num_envs=2)
    assert rows and {r["run"] for r in rows} == {run.name} and {r["suite"] for r in rows} == {"toy"}
    assert all(r["steps"] > 0 for r in rows)
    for r in rows:
        if r["outcome"] == "reached":
            assert 0.0 < r["mean_realised"] <= 1.0
        elif r["outcome"] == "violated":
            assert -1.0 <= r["mean_realised"] < 0.0
        else:
            assert r["mean_realised"] == 0.0
    # Every value is a learner's V(s, g): discounted success probabilities, within [-1, 1] up to fit error.
    assert all(-1.5 < r["mean_value"] < 1.5 for r in rows)
    out = tmp_path / "calibration.csv"
    calibration.write_csv_atomic(out, calibration.COLUMNS, rows)
    table = calibration.summary(calibration.read_rows([out])).splitlines()
    assert len(table) == 2 + len(rows) and table[2].startswith(f"| {run.name} | toy |")


def test_bad_input_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "eval.csv").write_text("method,seed,task,success\nltlx,0,a,1\n")
    assert calibration.main(["--summarise", str(tmp_path / "eval.csv")]) == 2
    assert calibration.main(["--run", str(tmp_path / "missing"), "--suite", "toy", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "not a critic_calibration CSV" in err[0] and err[1].startswith("error:")
    assert not (tmp_path / "x.csv").exists()
