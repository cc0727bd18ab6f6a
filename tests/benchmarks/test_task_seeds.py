"""benchmarks/task_seeds.py: one suite over several seeds, task by task."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.repo_scripts import load_script

task_seeds = load_script("benchmarks/task_seeds.py")


def _eval_csv(path: Path, seed: int, outcomes: dict[str, list[int]], earlier: bool = False) -> Path:
    rows = [{"run": f"r{seed}", "method": "ltlx", "seed": seed, "env_step": 300_000, "suite": "s", "task": task,
             "episode": i, "success": v, "violation": 0} for task, vs in outcomes.items() for i, v in enumerate(vs)]  # fmt: skip
    if earlier:  # an earlier checkpoint's rows in the same file are not the run's final result
        rows += [{**rows[0], "env_step": 100_000, "success": 0} for _ in range(8)]
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_each_task_gets_its_seeds_and_their_mean(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    files = [
        _eval_csv(tmp_path / "s2.csv", 2, {"f1": [1, 1], "f2": [1, 0]}, earlier=True),
        _eval_csv(tmp_path / "s0.csv", 0, {"f1": [1, 1], "f2": [0, 0]}),
        _eval_csv(tmp_path / "s1.csv", 1, {"f1": [1, 1], "f2": [1, 1]}),
    ]
    out = tmp_path / "table.md"
    assert task_seeds.main([*map(str, files), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert out.read_text() == text
    assert text.splitlines()[0] == "| task | seed 0 | seed 1 | seed 2 | mean [95 % t] |"
    assert "| f1 | 1.00 | 1.00 | 1.00 | 1.000 [1.000, 1.000] |" in text
    # f2: 0, 1 and 0.5 (seed 2's earlier rows left out); the interval is cut to [0, 1]
    assert "| f2 | 0.00 | 1.00 | 0.50 | 0.500 [0.000, 1.000] |" in text
    assert "| all | 0.50 | 1.00 | 0.75 | 0.750 [" in text


def test_bad_input_is_one_line_and_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = _eval_csv(tmp_path / "a.csv", 0, {"f1": [1]})
    assert task_seeds.main([str(a), str(a)]) == 2
    assert capsys.readouterr().err.strip() == "error: two files have the same training seed"
    assert task_seeds.main([str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err


def test_successes_only_gives_mean_steps_to_success(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = [{"run": "r", "method": "ltlx", "seed": 0, "env_step": 1, "suite": "s", "task": "f1", "episode": i,
             "success": s, "violation": 0, "steps": n} for i, (s, n) in enumerate([(1, 100), (1, 300), (0, 1000)])]  # fmt: skip
    pd.DataFrame(rows).to_csv(tmp_path / "a.csv", index=False)
    assert task_seeds.main([str(tmp_path / "a.csv"), "--metric", "steps", "--successes"]) == 0
    assert "| f1 | 200.0 | 200.000 [200.000, 200.000] |" in capsys.readouterr().out  # the timeout left out
