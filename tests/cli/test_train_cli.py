"""`ltlx train`: run folders, presets, overrides, resume, and one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
import yaml

from ltlx.cli.app import main

pytestmark = pytest.mark.spot
TINY = ["--set", "env.num_envs=2", "--set", "explorer.log_every=200", "--set", "explorer.refresh_every=200",
        "--set", "explorer.lspi.warmup=200", "--set", "agent.learning_starts=100"]  # fmt: skip


def test_train_prints_the_run_folder_last_and_fills_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["train", "toy", "--preset", "quick", "--steps", "400", "--seed", "3", "--results", str(tmp_path), "-q", *TINY])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 0
    run = Path(out[-1])
    assert run.parent == tmp_path / "runs" / "toy" and run.name.startswith("toy__ltlx__seed3__")
    config = yaml.safe_load((run / "config.resolved.yaml").read_text())
    assert config["total_steps"] == 400 and config["seed"] == 3 and config["checkpoint_every"] == 3000  # preset, then --steps
    assert config["env"]["num_envs"] == 2
    for name in ("run.json", "metrics.csv", "goals.csv", "hypotheses.csv", "checkpoint.pt", "policy.pt"):
        assert (run / name).is_file(), name
    assert pd.read_csv(run / "metrics.csv")["step"].iloc[-1] == 400
    # The learning curve: the toy suite evaluated at step 0 and at the end, 20 episodes each.
    curve = pd.read_csv(run / "eval" / "toy.csv")
    assert curve.groupby("env_step").size().to_dict() == {0: 20, 400: 20}
    assert not curve.isna().any().any() and set(curve["method"]) == {"ltlx"} and set(curve["run"]) == {run.name}

    # --resume with more steps continues the same folder
    code = main(["train", "--resume", str(run), "--steps", "600", "-q"])
    assert code == 0 and capsys.readouterr().out.strip().splitlines()[-1] == str(run)
    m = pd.read_csv(run / "metrics.csv")
    assert m["step"].iloc[-1] == 600 and m["step"].is_unique
    curve = pd.read_csv(run / "eval" / "toy.csv")  # resuming appends, never duplicates
    assert curve.groupby("env_step").size().to_dict() == {0: 20, 400: 20, 600: 20}
    # run.json keeps the start's commit and adds each resume's own record
    info = json.loads((run / "run.json").read_text())
    (resumed,) = info["resumes"]
    assert resumed["from_step"] == 400 and resumed["total_steps"] == 600
    assert "argv" in resumed and resumed["git"] == info["git"]
    # a damaged run.json is not replaced by a stub when the run is resumed again
    (run / "run.json").write_text("{not json")
    assert main(["train", "--resume", str(run), "--steps", "700", "-q"]) == 0
    assert (run / "run.json").read_text() == "{not json"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "toy", "--preset", "fast"], "has no preset 'fast' (presets: quick)"),
        (["train", "toy", "--set", "explorer.tau_reachable=high"], "explorer.tau_reachable: expected a number"),
        (["train", "toy", "--set", "explorer.count_mode=often"], "count_mode: expected one of onset, step"),
        (["train", "toy", "--set", "explorer.novelty=local"], "novelty: expected one of global, from-state"),
        (["train", "toy", "--set", "explorer.label_count_epsilon=-1"], "label_count_epsilon: must be >= 0"),
        (["train", "toy", "--set", "env.name=toy-continuous", "--set", "eval_suite=toy-continuous", "--set", "agent.algo=sac",
          "--set", "explorer.label_count_epsilon=1"], "label_count_epsilon is an ε for discrete actions"),
        (["train", "toy", "--set", "agent.algo=sac"], "agent.algo sac needs a Box action space"),
        (["train", "toy", "--set", "env.kwargs.history=0"], "history must be a positive int"),
        (["train", "toy", "--set", "env.kwargs.history=two"], "history must be a positive int"),
        (["train", "nope"], "unknown experiment 'nope'"),
        (["train"], "name an EXPERIMENT"),
        (["train", "toy", "--resume", "x"], "only --steps may change it"),
        (["train", "--resume", "/nonexistent/run"], "is not a run folder"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    code = main([*argv, "--results", str(tmp_path), "-q"] if argv[:2] != ["train", "--resume"] else argv)
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def _presets() -> list[tuple[str, str]]:
    from ltlx.config.registry import load_registry

    reg = load_registry()
    return [(name, p) for name, exp in sorted(reg.experiments.items()) for p in sorted(exp.presets)]


@pytest.mark.parametrize(("experiment", "preset"), _presets())
def test_every_preset_resolves_to_a_valid_config(experiment: str, preset: str) -> None:
    from ltlx.cli.train_cmd import resolve_config

    cfg = resolve_config(experiment, preset=preset, overrides=[], seed=None, steps=None, device=None)
    assert cfg.name == experiment
    if preset == "quick":  # the smoke-sized runs
        assert cfg.total_steps <= 100_000
    elif preset == "symbolic":  # MiniGrid's CPU-sized observation: the symbolic view and an MLP, budget unchanged
        full = resolve_config(experiment, preset=None, overrides=[], seed=None, steps=None, device=None)
        assert cfg.env.kwargs["observation"] == "symbolic" and cfg.agent.dqn.encoder == "flat"
        assert full.env.kwargs["observation"] == "rgb" and cfg.total_steps == full.total_steps
    elif preset == "reference":  # the symbolic preset on the paper's single layout, evaluated there
        full = resolve_config(experiment, preset=None, overrides=[], seed=None, steps=None, device=None)
        assert dict(cfg.env.kwargs) == {"observation": "symbolic", "layout": "reference"} and cfg.agent.dqn.encoder == "flat"
        assert cfg.eval_suite == "minigrid-reference" and full.eval_suite == "minigrid-unlock"
        assert cfg.total_steps == full.total_steps
    elif preset == "reference-tuned":  # the reference preset plus the settings measured best there
        reference = resolve_config(experiment, preset="reference", overrides=[], seed=None, steps=None, device=None)
        assert cfg.env == reference.env and cfg.eval_suite == reference.eval_suite
        assert cfg.agent.updates_per_step == 4 * reference.agent.updates_per_step and cfg.agent.dqn.eps_per_goal
        assert cfg.agent.replay.relabel_changed and cfg.explorer.relaxation_bound and cfg.explorer.evidence_strength > 0
        assert not reference.explorer.relaxation_bound and reference.explorer.evidence_strength == 0
    else:
        pytest.fail(f"preset {preset!r} has no check here")


def test_ltlx_results_names_the_default_results_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LTLX_RESULTS", str(tmp_path / "elsewhere"))
    assert main(["train", "toy", "--steps", "200", "--set", "checkpoint_every=200", "--set", "eval_episodes=2", "-q", *TINY]) == 0
    run = Path(capsys.readouterr().out.strip().splitlines()[-1])
    assert run.parent == tmp_path / "elsewhere" / "runs" / "toy"


def test_fork_goes_on_from_the_checkpoint_under_changed_settings(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "toy", "--preset", "quick", "--steps", "600", "--results", str(tmp_path), "-q", *TINY]) == 0
    source = Path(capsys.readouterr().out.strip().splitlines()[-1])
    # `ltlx eval` files of the source's checkpoint, and of one the fork will not share
    shutil.copy(source / "eval" / "toy.csv", source / "eval" / "toy.step600.csv")
    shutil.copy(source / "eval" / "toy.csv", source / "eval" / "toy.step900.csv")
    before = {p.name: p.read_bytes() for p in source.iterdir() if p.is_file()}
    code = main(["train", "--fork", str(source), "--set", "explorer.label_count_epsilon=1.0", "--steps", "800", "--results", str(tmp_path), "-q"])
    assert code == 0
    fork = Path(capsys.readouterr().out.strip().splitlines()[-1])
    assert fork != source and fork.parent == source.parent
    config = yaml.safe_load((fork / "config.resolved.yaml").read_text())
    assert config["explorer"]["label_count_epsilon"] == 1.0 and config["total_steps"] == 800
    info = json.loads((fork / "run.json").read_text())
    assert info["forked_from"] == {"run": str(source), "step": 600, "overrides": ["explorer.label_count_epsilon=1.0", "total_steps=800"]}
    # the fork's history up to the checkpoint is the source's; after it, its own rows
    src, m = pd.read_csv(source / "metrics.csv"), pd.read_csv(fork / "metrics.csv")
    assert m["step"].iloc[-1] == 800 and m["step"].is_unique
    pd.testing.assert_frame_equal(m[m["step"] <= 600].reset_index(drop=True), src)
    curve = pd.read_csv(fork / "eval" / "toy.csv")
    assert curve.groupby("env_step").size().to_dict() == {0: 20, 600: 20, 800: 20} and set(curve["run"]) == {fork.name}
    assert sorted(f.name for f in (fork / "eval").iterdir()) == ["toy.csv", "toy.step600.csv"]
    # the source is left as it was
    assert {p.name: p.read_bytes() for p in source.iterdir() if p.is_file()} == before


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--seed", "3", "--steps", "800"], "only --set, --steps and --device may change it"),
        (["--steps", "600"], "not past the checkpoint's step 600: pass --steps"),
        (["--set", "explorer.novelty=local", "--steps", "800"], "novelty: expected one of global, from-state"),
        (["--set", "agent.dqn.hidden=[8]", "--steps", "800"], "the checkpoint does not fit this run's settings: Error(s) in loading state_dict"),
        (["--set", 'env.kwargs={"bogus": 1}', "--steps", "800"], "env.kwargs: toy takes no argument 'bogus'"),
    ],
)
def test_a_refused_fork_is_one_line_and_leaves_no_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str) -> None:
    assert main(["train", "toy", "--preset", "quick", "--steps", "600", "--results", str(tmp_path), "-q", *TINY]) == 0
    source = Path(capsys.readouterr().out.strip().splitlines()[-1])
    code = main(["train", "--fork", str(source), *extra, "--results", str(tmp_path), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert [p.name for p in source.parent.iterdir()] == [source.name]
