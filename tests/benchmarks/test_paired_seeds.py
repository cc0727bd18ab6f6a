"""benchmarks/paired_seeds.py: one setting against another, seed by seed."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.repo_scripts import load_script

paired = load_script("benchmarks/paired_seeds.py")


def _eval_csv(path: Path, seed: int, successes: list[int], env_step: int = 300_000, earlier: list[int] | None = None) -> Path:
    rows = [{"run": f"r{seed}", "method": "ltlx", "seed": seed, "env_step": env_step, "suite": "avoidance",
             "task": f"t{i}", "episode": i, "success": s, "violation": 0} for i, s in enumerate(successes)]  # fmt: skip
    for i, s in enumerate(earlier or []):  # an earlier checkpoint's rows in the same file are not the run's final result
        rows.append({**rows[0], "env_step": env_step // 2, "episode": i, "success": s})
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_pairs_by_seed_and_tests_the_differences(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = [_eval_csv(tmp_path / f"b{s}.csv", s, succ) for s, succ in ((0, [1, 0, 0, 1]), (1, [1, 1, 0, 0]), (2, [1, 1, 1, 0]))]
    treated = [
        _eval_csv(tmp_path / f"t{s}.csv", s, succ, earlier=[0, 0, 0, 0])
        for s, succ in ((2, [1, 1, 1, 1]), (0, [1, 1, 0, 1]), (1, [1, 1, 1, 0]), (7, [0, 0, 0, 0]))
    ]
    out = tmp_path / "table.md"
    assert paired.main(["--base", "raw", *map(str, base), "--treated", "sqrt", *map(str, treated), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert out.read_text() == text
    # per seed: base 0.50 / 0.50 / 0.75, treated 0.75 / 0.75 / 1.00 (the earlier rows left out): +0.25 each
    assert "| 0 | 0.500 | 0.750 | +0.250 |" in text and "| 2 | 0.750 | 1.000 | +0.250 |" in text
    assert "| mean [95 % t] | 0.583 [" in text and "| +0.250 [+0.250, +0.250] |" in text
    # equal differences: no spread for the t-test to judge by, and the line says so instead of p = 0
    assert "over 3 seeds: every seed's difference is +0.250, so the paired t-test has no spread to judge by (no p-value); seeds without a pair, left out: 7" in text


def test_differences_that_vary_get_the_t_test(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = [_eval_csv(tmp_path / f"b{s}.csv", s, [1, 0, 0, 0]) for s in (0, 1, 2)]
    treated = [_eval_csv(tmp_path / f"t{s}.csv", s, succ) for s, succ in ((0, [1, 1, 0, 0]), (1, [1, 1, 1, 0]), (2, [1, 1, 1, 1]))]
    assert paired.main(["--base", "a", *map(str, base), "--treated", "b", *map(str, treated)]) == 0
    # differences +0.25, +0.50, +0.75: mean 0.5, sd 0.25, t = 0.5 / (0.25 / sqrt 3) = 3.46 on 2 df
    assert "over 3 seeds: paired t = 3.46, df = 2, two-sided p = 0.074" in capsys.readouterr().out


def test_task_keeps_one_task_s_episodes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def visits(seed: int, patrol: list[int], stay: list[int]) -> Path:
        rows = [{"seed": seed, "env_step": 300_000, "task": task, "episode": i, "accepting_visits": v}
                for task, values in (("patrol", patrol), ("stay", stay)) for i, v in enumerate(values)]  # fmt: skip
        path = tmp_path / f"{seed}_{sum(patrol)}.csv"
        pd.DataFrame(rows).to_csv(path, index=False)
        return path

    base = [visits(0, [4, 6], [900, 900]), visits(1, [5, 5], [10, 10])]
    treated = [visits(0, [6, 6], [0, 0]), visits(1, [6, 8], [0, 0])]
    argv = ["--base", "default", *map(str, base), "--treated", "pairs", *map(str, treated), "--metric", "accepting_visits"]
    assert paired.main([*argv, "--task", "patrol"]) == 0
    text = capsys.readouterr().out
    # the stays' hundreds of visits are left out: 5.0 -> 6.0 and 5.0 -> 7.0
    assert "| 0 | 5.000 | 6.000 | +1.000 |" in text and "| 1 | 5.000 | 7.000 | +2.000 |" in text
    assert "accepting_visits on patrol, pairs − default over 2 seeds: paired t = 3.00" in text
    assert paired.main([*argv, "--task", "patrol3"]) == 2
    assert "no episodes of task 'patrol3'" in capsys.readouterr().err


def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = _eval_csv(tmp_path / "a.csv", 0, [1, 0]), _eval_csv(tmp_path / "b.csv", 1, [1, 1])
    again = _eval_csv(tmp_path / "c.csv", 0, [1, 1])
    pd.DataFrame({"seed": [0], "env_step": [1]}).to_csv(tmp_path / "bad.csv", index=False)
    for argv, message in (
        (["--base", "raw", str(a), str(b), "--treated", "sqrt", str(a)], "at least two seeds in both settings"),
        (["--base", "raw", str(a), str(again), "--treated", "sqrt", str(b)], "seed 0 is given twice"),
        (["--base", "raw", str(tmp_path / "bad.csv"), "--treated", "sqrt", str(b)], "no success column"),
        (["--base", str(a), "--treated", "sqrt", str(b)], "--base: give a label, then the CSVs"),
        (["--base", "raw", str(tmp_path / "missing.csv"), "--treated", "sqrt", str(b)], "missing.csv"),
        (["--base", "raw", str(a), str(b), "--treated", "sqrt", str(again), str(b), "--out", str(a / "t.md")], "a.csv"),
    ):
        assert paired.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and err.count("\n") == 1
