"""The Ray backend on a real local Ray instance: the same trials, resume and comparison as the local pool."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

from ltlx.cli.app import main

pytestmark = [
    pytest.mark.slow,
    pytest.mark.spot,
    pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install 'ltlx[ray]'; scripts/test.sh --slow installs it)"),
]

TINY = ["--set", "env.num_envs=2", "--set", "explorer.log_every=200", "--set", "explorer.refresh_every=200",
        "--set", "explorer.lspi.warmup=200", "--set", "agent.learning_starts=100", "--set", "eval_episodes=2",
        "--set", "checkpoint_every=200"]  # fmt: skip


def test_a_sweep_on_local_ray_trains_evaluates_compares_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "sweep"
    argv = ["sweep", "toy", "toy-protogoal", "--seeds", "0", "--steps", "400", *TINY, "--backend", "ray", "--jobs", "2",
            "--out", str(out), "--reference-episodes", "1", "--final-episodes", "1", "-q"]  # fmt: skip
    assert main(argv) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == str(out)
    status = pd.read_csv(out / "status.csv", keep_default_na=False).set_index("job")
    assert (status["state"] == "finished").all() and (status["attempts"] == 1).all()
    assert list(status.index) == ["toy_seed0", "toy-protogoal_seed0", "reference:random", "reference:oracle", "final:toy_seed0", "final:toy-protogoal_seed0"]
    assert (status.loc[["toy_seed0", "toy-protogoal_seed0"], "steps_done"] == 400).all()
    compare = pd.read_csv(out / "compare_final.csv").set_index("method")
    assert set(compare.index) == {"ltlx", "protogoal", "random", "oracle"} and compare.loc["ltlx", "episodes"] == 8
    assert (out / "toy.png").is_file() and (out / "table.md").read_text().count("\n") == 6

    # a rerun on Ray finds everything done: nothing starts again
    assert main(argv) == 0
    again = pd.read_csv(out / "status.csv", keep_default_na=False).set_index("job")
    assert (again["attempts"] == 1).all() and (again["state"] == "finished").all()
