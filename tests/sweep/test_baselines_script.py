"""benchmarks/baselines.py is a named `ltlx sweep`: its documented commands map onto sweep arguments."""

from __future__ import annotations

import pytest

from tests.repo_scripts import load_script

baselines = load_script("benchmarks/baselines.py")


def test_the_documented_zones_command_is_one_sweep_into_results_baselines() -> None:
    args = baselines.parse_args(["zones", "--steps", "300000", "--seeds", "0", "1", "--jobs", "2", "--final-episodes", "2"])
    assert baselines.sweep_argv(args) == [
        "sweep", "zones", "zones-protogoal", "zones-gcrl", "zones-ltl2action", "--seeds", "0,1", "--steps", "300000", "--jobs", "2",
        "--final-episodes", "2", "--out", "results/baselines/zones", "--runs", "results/runs/baselines/zones",
    ]  # fmt: skip


def test_preset_eval_every_only_and_folders_pass_through() -> None:
    args = baselines.parse_args(["minigrid", "--seeds", "3", "--preset", "symbolic", "--eval-every", "25000", "--only", "minigrid",
                                 "--results", "/r", "--out", "/o"])  # fmt: skip
    argv = baselines.sweep_argv(args)
    assert argv[:3] == ["sweep", "minigrid", "--seeds"] and argv[3] == "3"
    assert argv[argv.index("--out") + 1] == "/o" and argv[argv.index("--runs") + 1] == "/r/runs/baselines/minigrid"
    assert argv[-4:] == ["--preset", "symbolic", "--set", "eval_every=25000"]


def test_an_experiment_outside_the_benchmark_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        baselines.parse_args(["zones", "--only", "minigrid"])
    assert exit_info.value.code == 2 and "--only: minigrid not in the zones benchmark" in capsys.readouterr().err
