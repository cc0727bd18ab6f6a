"""Resolved sweeps: thread settings, the record that makes a rerun resume, labels, the status table."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.config.schema import METHODS, ExperimentConfig
from ltlx.sweep.compare import arm_labels
from ltlx.sweep.grid import SweepGrid, TrialSpec, parse_axes
from ltlx.sweep.jobs import CHECKPOINT_FILE
from ltlx.sweep.plan import SweepLayout, SweepMismatch, SweepPlan, build_plan, check_same_study, default_root, grid_command, thread_key, write_record
from ltlx.sweep.status import FAILED, JobStatus, read_status, write_status


REGISTRY = load_registry()


def _plan(tmp_path: Path, grid: SweepGrid, runs: Path | None = None) -> SweepPlan:
    """The plan with the registry's own resolution (the CLI adds Spot's and the env's checks)."""

    def resolve(spec: TrialSpec, overrides: Sequence[str]) -> ExperimentConfig:
        steps = [f"total_steps={grid.steps}"] if grid.steps is not None else []
        return REGISTRY.experiment(spec.experiment, [*overrides, f"seed={spec.seed}", *steps])

    layout = SweepLayout(tmp_path / "sweep", runs or tmp_path / "sweep" / "trials")
    return build_plan(grid, layout, lambda name: REGISTRY.experiment(name).method, resolve, threads=1)


def test_thread_key_sets_the_section_of_each_methods_learner() -> None:
    assert {m: thread_key(m, 1) for m in METHODS} == {
        "ltlx": "agent.num_threads=1", "protogoal": "agent.num_threads=1", "gcrl-ltl": "agent.num_threads=1",
        "ltl2action": "ltl2action.num_threads=1",
    }  # fmt: skip
    assert thread_key("ltlx", 3) == "agent.num_threads=3"


def test_the_checkpoint_name_is_the_engines() -> None:
    from ltlx.train.checkpoint import CHECKPOINT_NAME

    assert CHECKPOINT_FILE == CHECKPOINT_NAME


def test_plan_resolves_every_trial_with_the_thread_setting_first(tmp_path: Path) -> None:
    grid = SweepGrid(experiments=("toy", "toy-ltl2action"), seeds=(0, 1), axes=parse_axes(["eval_every=500"]), steps=None)
    plan = _plan(tmp_path, grid)
    assert [t.id for t in plan.trials] == ["toy_seed0", "toy-ltl2action_seed0", "toy_seed1", "toy-ltl2action_seed1"]
    assert plan.trials[0].train_overrides == ("agent.num_threads=1", "eval_every=500")
    assert plan.trials[1].train_overrides == ("ltl2action.num_threads=1", "eval_every=500")
    assert [t.target_steps for t in plan.trials[:2]] == [REGISTRY.experiment("toy").total_steps, REGISTRY.experiment("toy-ltl2action").total_steps]
    assert plan.suites == ("toy",) and plan.suite_dir("toy") == plan.layout.root
    assert {t.method for t in plan.trials} == {"ltlx", "ltl2action"}


def test_a_rerun_must_be_the_same_study_but_may_grow_the_budget(tmp_path: Path) -> None:
    axes = parse_axes(["agent.batch_size=64,128"])
    plan = _plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1), axes=axes, steps=1000))
    check_same_study(plan)  # no record yet
    write_record(plan, ["ltlx", "sweep", "toy"])
    record = json.loads(plan.layout.record.read_text())
    assert record["grid"]["seeds"] == [0, 1] and record["grid"]["steps"] == 1000 and len(record["trials"]) == 4
    assert record["command"] == "ltlx sweep toy --seeds 0,1 --steps 1000 --set agent.batch_size=64,128"
    assert record["trials"][0]["overrides"] == ["agent.num_threads=1", "agent.batch_size=64"]
    check_same_study(plan)
    check_same_study(_plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1), axes=axes, steps=5000)))  # extends

    other_seeds = _plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1, 2), axes=axes, steps=1000))
    with pytest.raises(SweepMismatch, match=re.escape("its seeds is 0,1, not 0,1,2; rerun its own command (ltlx sweep toy --seeds 0,1")):
        check_same_study(other_seeds)
    other_values = _plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1), axes=parse_axes(["agent.batch_size=64,256"]), steps=1000))
    with pytest.raises(SweepMismatch, match="its set is agent.batch_size=64,128, not agent.batch_size=64,256"):
        check_same_study(other_values)
    with pytest.raises(SweepMismatch, match="budget of 1,000 steps; --steps can grow a sweep, not shrink it"):
        check_same_study(_plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1), axes=axes, steps=500)))
    with pytest.raises(SweepMismatch, match="keeps its run folders in"):
        check_same_study(_plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0, 1), axes=axes, steps=1000), runs=tmp_path / "elsewhere"))
    plan.layout.record.write_text("{not json")
    with pytest.raises(SweepMismatch, match="is not a sweep record"):
        check_same_study(plan)


def test_default_folder_is_a_function_of_the_study_not_the_budget(tmp_path: Path) -> None:
    a = default_root(tmp_path, SweepGrid(experiments=("zones", "zones-gcrl"), seeds=(0, 1), steps=100))
    assert a == default_root(tmp_path, SweepGrid(experiments=("zones", "zones-gcrl"), seeds=(0, 1), steps=900))
    assert a != default_root(tmp_path, SweepGrid(experiments=("zones", "zones-gcrl"), seeds=(0, 1, 2)))
    assert a.parent == tmp_path / "sweeps" and re.fullmatch(r"zones\+zones-gcrl__[0-9a-f]{8}", a.name)


def test_grid_command_quotes_what_a_shell_would_split() -> None:
    grid = SweepGrid(experiments=("zones",), seeds=(0, 1, 2), axes=parse_axes(["agent.sac.hidden=[64, 64],[256, 256]"]), preset="quick")
    assert grid_command(grid) == "ltlx sweep zones --seeds 0,1,2 --preset quick --set 'agent.sac.hidden=[64, 64],[256, 256]'"


def test_arms_are_labelled_by_method_only_when_that_is_unambiguous(tmp_path: Path) -> None:
    baselines = _plan(tmp_path, SweepGrid(experiments=("toy", "toy-protogoal"), seeds=(0, 1)))
    assert arm_labels(baselines.trials) == {"toy_seed0": "ltlx", "toy-protogoal_seed0": "protogoal", "toy_seed1": "ltlx", "toy-protogoal_seed1": "protogoal"}
    grid = _plan(tmp_path, SweepGrid(experiments=("toy",), seeds=(0,), axes=parse_axes(["agent.batch_size=64,128"])))
    assert set(arm_labels(grid.trials).values()) == {"toy agent.batch_size=64", "toy agent.batch_size=128"}


def test_status_table_round_trips_and_a_foreign_file_reads_as_empty(tmp_path: Path) -> None:
    rows = [
        JobStatus(job="toy_seed0", kind="train", experiment="toy", seed=0, state=FAILED, attempts=2, steps_done=400, target_steps=800,
                  wall_s=12.5, last_success=0.25, run="/r", log="/l", error='exit code 2: error: "quoted", with commas'),
        JobStatus(job="reference:random", kind="reference", experiment="toy"),
    ]  # fmt: skip
    path = tmp_path / "status.csv"
    write_status(path, rows)
    back = read_status(path)
    assert back["toy_seed0"] == rows[0]
    assert back["reference:random"].seed is None and math.isnan(back["reference:random"].last_success)
    path.write_text("something,else\n1,2\n")
    assert read_status(path) == {} and read_status(tmp_path / "missing.csv") == {}


def test_significance_lines_name_the_test_or_why_there_is_none() -> None:
    import pandas as pd

    from ltlx.sweep.compare import significance_markdown

    table = pd.DataFrame([
        {"method": "gcrl-ltl", "reference": "ltlx", "budget": 1000, "runs": 5, "reference_runs": 5, "success_rate": 0.56,
         "reference_success_rate": 0.95, "difference": -0.39, "t": -7.1, "df": 6.2, "p_value": 0.00034, "hedges_g": -4.0},
        {"method": "one-seed", "reference": "ltlx", "budget": 1000, "runs": 1, "reference_runs": 5, "success_rate": 0.8,
         "reference_success_rate": 0.95, "difference": -0.15, "t": math.nan, "df": math.nan, "p_value": math.nan, "hedges_g": math.nan},
    ])  # fmt: skip
    lines = significance_markdown(table).strip().splitlines()
    assert lines[0] == "Final success over seeds against ltlx (Welch's t-test, two-sided):"
    assert lines[2] == "- gcrl-ltl (5 seeds) 0.56 vs 0.95 (5 seeds): difference -0.39; t = -7.10, df = 6.2, p = 0.00034, Hedges' g = -4.00"
    assert lines[3] == "- one-seed (1 seed) 0.80 vs 0.95 (5 seeds): difference -0.15; one seed on a side: no test"
    assert significance_markdown(table.iloc[0:0]) == ""
