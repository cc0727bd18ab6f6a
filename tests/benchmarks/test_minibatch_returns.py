"""benchmarks/minibatch_returns.py: how the n-step returns of a run's minibatches end, as trained
and with agent.replay fields changed for the draw."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.config.run_dir import load_run_config
from tests.cli.toy_run import train_tiny_toy
from tests.repo_scripts import load_script

returns = load_script("benchmarks/minibatch_returns.py")


def test_the_shares_of_a_trained_run_s_minibatches_add_up_and_follow_the_replay_settings(tmp_path: Path) -> None:
    run = train_tiny_toy(tmp_path / "run")
    trained = returns.sample_shares(run, [], batches=8)
    assert trained["rows"] == 8 * load_run_config(run).agent.batch_size
    assert trained["reached"] + trained["violated"] + trained["neither"] == pytest.approx(1.0, abs=1e-3)
    assert trained["setting"] == "as trained" and trained["env_step"] == 800
    # Without hindsight goals no row is relabelled: only the collected goals' own outcomes remain.
    none = returns.sample_shares(run, ["strategy=none"], batches=8)
    assert none["violated_relabelled"] == 0 and none["setting"] == "strategy=none"
    assert none["reached"] != trained["reached"]
    # Violation goals break where the agent brought a proposition about: more rows end in R = -1.
    violation = returns.sample_shares(run, ["violation_share=1.0"], batches=8)
    assert violation["violated"] > trained["violated"] and violation["violated_relabelled"] > trained["violated_relabelled"]


def test_bad_input_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = train_tiny_toy(tmp_path / "run")
    assert returns.main(["--run", str(run), "--set", "violation_share=2"]) == 2
    assert returns.main(["--run", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "violation_share" in err[0] and err[1].startswith("error:")
