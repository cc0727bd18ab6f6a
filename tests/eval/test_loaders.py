"""Policies by method: registered run loaders, scripted references, clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.config.run_dir import create_run_dir
from ltlx.config.schema import EnvConfig, ExperimentConfig
from ltlx.eval import loaders
from ltlx.eval.loaders import PolicyLoadError, load_run_policy, register_run_loader, scripted_policy
from ltlx.eval.policies import OraclePolicy, RandomPolicy
from ltlx.eval.protocol import SeedablePolicy, TaskPolicy


def _run(tmp_path: Path, method: str) -> Path:
    config = ExperimentConfig(name="toy-eval", description="loader test", method=method, env=EnvConfig(name="toy"), total_steps=10)
    return create_run_dir(tmp_path, config, argv=["test"])


def test_scripted_methods_are_task_policies() -> None:
    rnd = scripted_policy("random", "zones", seed=3)
    assert isinstance(rnd, RandomPolicy) and isinstance(rnd, TaskPolicy) and isinstance(rnd, SeedablePolicy)
    assert rnd.act(__import__("numpy").zeros((4, 76)), __import__("numpy").zeros((4, 4), bool)).shape == (4, 2)
    oracle = scripted_policy("oracle", "toy")
    assert isinstance(oracle, OraclePolicy) and isinstance(oracle, TaskPolicy) and oracle.method == "oracle"
    with pytest.raises(PolicyLoadError, match="toy grid and ZoneEnv"):
        scripted_policy("oracle", "minigrid")
    with pytest.raises(PolicyLoadError, match="unknown scripted method 'nope'"):
        scripted_policy("nope", "toy")


def test_a_method_without_loader_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # every method has a loader now; unregister one to exercise the error
    monkeypatch.setattr(loaders, "_RUN_LOADERS", {k: v for k, v in loaders._RUN_LOADERS.items() if k != "protogoal"})
    run = _run(tmp_path, "protogoal")
    with pytest.raises(PolicyLoadError, match=r"method 'protogoal', which has no policy loader yet \(loadable methods: .*ltlx"):
        load_run_policy(run)
    with pytest.raises(PolicyLoadError, match="is not a run folder"):
        load_run_policy(tmp_path)


def test_registered_loaders_are_dispatched_by_the_runs_method(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(loaders, "_RUN_LOADERS", dict(loaders._RUN_LOADERS))
    run = _run(tmp_path, "gcrl-ltl")
    seen = []

    def load(run_dir: Path, device: str) -> TaskPolicy:
        seen.append((run_dir, device))
        policy = OraclePolicy()
        policy.method, policy.run = "gcrl-ltl", run_dir.name
        return policy

    register_run_loader("gcrl-ltl", load)
    policy, config = load_run_policy(run, "cpu")
    assert seen == [(run, "cpu")] and policy.run == run.name and config.method == "gcrl-ltl"
    register_run_loader("gcrl-ltl", lambda run_dir, device: object())  # type: ignore[arg-type,return-value]
    with pytest.raises(PolicyLoadError, match="did not return a TaskPolicy"):
        load_run_policy(run)
