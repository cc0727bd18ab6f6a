"""`ltlx train` for the baselines: same run folders, learning-curve CSVs and resume as the explorer."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from ltlx.cli.app import main

pytestmark = pytest.mark.spot


def _last_line(capsys: pytest.CaptureFixture[str]) -> Path:
    return Path(capsys.readouterr().out.strip().splitlines()[-1])


def test_ltl2action_trains_evaluates_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "toy-ltl2action", "--steps", "1000", "--results", str(tmp_path), "-q"]) == 0
    run = _last_line(capsys)
    assert run.name.startswith("toy__ltl2action__seed0__") and (run / "checkpoint.pt").is_file()
    metrics = pd.read_csv(run / "metrics.csv")
    assert metrics["step"].iloc[0] == 0 and metrics["step"].iloc[-1] >= 1000
    curve = pd.read_csv(run / "eval" / "toy.csv")
    end = int(metrics["step"].iloc[-1])
    assert curve.groupby("env_step").size().to_dict() == {0: 20, end: 20} and set(curve["method"]) == {"ltl2action"}
    # as for every method, the evaluation lives in RUN/eval/ only; metrics.csv holds the training side
    assert not [c for c in metrics.columns if c.startswith("eval/")] and metrics["updates"].iloc[-1] == len(metrics) - 1

    assert main(["train", "--resume", str(run), "--steps", "1600", "-q"]) == 0 and _last_line(capsys) == run
    curve = pd.read_csv(run / "eval" / "toy.csv")
    assert curve.groupby("env_step").size().min() == 20 and not curve.duplicated(["env_step", "episode"]).any()
    assert main(["eval", "--tasks", "toy", "--run", str(run), "--episodes", "1"]) == 0


def test_gcrl_trains_and_is_evaluated_on_ltl_tasks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "toy-gcrl", "--steps", "600", "--set", "agent.learning_starts=200", "--results", str(tmp_path), "-q"]) == 0
    run = _last_line(capsys)
    assert run.name.startswith("toy-continuous__gcrl-ltl__seed0__") and (run / "gcrl.json").is_file()
    # the learning curve on the LTL suite, written during training from the live networks
    curve = pd.read_csv(run / "eval" / "toy-continuous.csv")
    assert curve.groupby("env_step").size().to_dict() == {0: 20, 600: 20} and set(curve["method"]) == {"gcrl-ltl"}
    assert main(["eval", "--tasks", "toy-continuous", "--run", str(run), "--episodes", "1"]) == 0
    rows = pd.read_csv(next((run / "eval").glob("toy-continuous.step*.csv")))
    assert len(rows) == 8 and set(rows["method"]) == {"gcrl-ltl"}
    # the reloaded checkpoint plays the curve's last evaluation episode for episode
    last = curve[curve["env_step"] == 600].set_index("episode").loc[rows["episode"]]
    cols = ["task", "success", "violation", "steps"]
    assert (last[cols].to_numpy() == rows[cols].to_numpy()).all()


def test_gcrl_refuses_a_learner_that_reads_a_next_goal(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "toy-gcrl", "--steps", "100", "--set", "agent.sac.next_goal_share=0.5", "--results", str(tmp_path), "-q"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "next_goal_share" in err and "GCRL-LTL" in err
    assert not list(tmp_path.rglob("checkpoint.pt"))


def test_protogoal_trains_through_the_explorer_loop_evaluates_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sets = ["--set", "checkpoint_every=600", "--set", "eval_every=600"]
    assert main(["train", "toy-protogoal", "--steps", "1200", *sets, "--results", str(tmp_path), "-q"]) == 0
    run = _last_line(capsys)
    assert run.name.startswith("toy__protogoal__seed0__") and (run / "policy.pt").is_file()
    hyps = pd.read_csv(run / "hypotheses.csv")
    assert set(hyps["template"]) == {"protogoal"} and (hyps["nodes"] == 0).all()
    assert set(hyps["outcome"]) <= {"accepted", "violated", "timeout", "time_limit", "env_terminated", "interrupted"}
    curve = pd.read_csv(run / "eval" / "toy.csv")
    assert set(curve["method"]) == {"protogoal"} and sorted(set(curve["env_step"])) == [0, 600, 1200]
    assert main(["train", "--resume", str(run), "--steps", "1800", "-q"]) == 0 and _last_line(capsys) == run
    assert pd.read_csv(run / "metrics.csv")["step"].iloc[-1] == 1800
    assert main(["eval", "--tasks", "toy", "--run", str(run), "--episodes", "1"]) == 0
    rows = pd.read_csv(next((run / "eval").glob("toy.step*.csv")))
    assert set(rows["method"]) == {"protogoal"}
