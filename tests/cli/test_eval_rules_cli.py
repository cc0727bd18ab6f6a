"""`ltlx eval --set explorer.RULE=VALUE`: a trained explorer evaluated under another rule, same weights."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.cli.app import main
from ltlx.eval.results_csv import read_eval_csv
from tests.cli.toy_run import train_tiny_toy

pytestmark = pytest.mark.spot


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return train_tiny_toy(tmp_path_factory.mktemp("rules") / "run")


def _eval(run_dir: Path, out: Path, *rules: str) -> list[str]:
    sets = [arg for rule in rules for arg in ("--set", rule)]
    return ["eval", "--tasks", "toy", "--run", str(run_dir), "-n", "2", "--num-envs", "4", "--out", str(out), *sets]


def test_a_rule_changes_the_evaluation_reproducibly_and_leaves_the_default_file_alone(run_dir: Path, tmp_path: Path) -> None:
    assert main(_eval(run_dir, tmp_path / "greedy.csv")) == 0
    assert main(_eval(run_dir, tmp_path / "random.csv", "explorer.eval_epsilon=1.0")) == 0
    assert main(_eval(run_dir, tmp_path / "random_again.csv", "eval_epsilon=1")) == 0
    greedy, random, again = (read_eval_csv(tmp_path / n).sort_values(["task", "episode"]).reset_index(drop=True)
                             for n in ("greedy.csv", "random.csv", "random_again.csv"))  # fmt: skip
    cols = ["task", "episode", "success", "violation", "steps"]
    assert random[cols].equals(again[cols])
    assert not random[cols].equals(greedy[cols])
    # The rows say which rule they were evaluated under, so --compare keeps them apart.
    assert set(greedy["method"]) == {"ltlx"} and set(random["method"]) == {"ltlx[eval_epsilon=1.0]"}
    assert set(again["method"]) == {"ltlx[eval_epsilon=1]"}
    assert not (run_dir / "eval").exists() or not list((run_dir / "eval").glob("toy.step*.csv"))


def test_the_learners_guards_are_evaluation_rules_on_the_same_weights(run_dir: Path, tmp_path: Path) -> None:
    assert main(_eval(run_dir, tmp_path / "guarded.csv", "agent.dqn.loop_guard=true")) == 0
    assert main(_eval(run_dir, tmp_path / "again.csv", "agent.dqn.loop_guard=true")) == 0
    guarded, again = (read_eval_csv(tmp_path / n).sort_values(["task", "episode"]).reset_index(drop=True) for n in ("guarded.csv", "again.csv"))
    cols = ["task", "episode", "success", "violation", "steps"]
    assert guarded[cols].equals(again[cols]) and set(guarded["method"]) == {"ltlx[dqn.loop_guard=true]"}
    from ltlx.explorer.policy import load_task_policy

    assert not load_task_policy(run_dir).explorer.agent.config.loop_guard  # the run itself is unchanged


@pytest.mark.parametrize(
    ("rules", "message"),
    [
        (["explorer.nope=1"], "'explorer.nope' is not an evaluation rule"),
        (["explorer.forced_edges=maybe"], "explorer.forced_edges: expected bool, got 'maybe'"),
        (["explorer.eval_last_resort=maybe"], "explorer.eval_last_resort: expected bool, got 'maybe'"),
        (["explorer.eval_retries=true"], "explorer.eval_retries: expected int or null, got True"),
        (["explorer.eval_epsilon=2"], "eval_epsilon: must be in [0, 1], got 2"),
        (["explorer.stay_goal=hold"], "stay_goal: expected one of maintain, reach, got 'hold'"),
        (["explorer.eval_retries="], "expected explorer.RULE=VALUE"),
        (["no-equals-sign"], "expected explorer.RULE=VALUE"),
        (["task_graph.exclusive=1"], "task_graph.exclusive: expected true or false, got 1"),
        (["agent.dqn.loop_guard=yes please"], "agent.dqn.loop_guard: expected true or false, got 'yes please'"),
        # the toy grid's propositions can hold together
        (["task_graph.exclusive=true"], "env 'toy' declares no propositions that exclude each other"),
    ],
)
def test_bad_rules_are_one_line_errors(run_dir: Path, tmp_path: Path, capsys, rules: list[str], message: str) -> None:
    assert main(_eval(run_dir, tmp_path / "x.csv", *rules)) == 2
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "x.csv").exists()


def test_a_rule_needs_its_own_file_and_a_trained_explorer(run_dir: Path, tmp_path: Path, capsys) -> None:
    assert main(["eval", "--tasks", "toy", "--run", str(run_dir), "--set", "explorer.forced_edges=false"]) == 2
    assert "--set needs --out" in capsys.readouterr().err
    assert main(["eval", "--tasks", "toy", "--method", "random", "--set", "explorer.forced_edges=false", "--out", "r.csv"]) == 2
    assert "does not apply to --method" in capsys.readouterr().err
    assert main(["eval", "--compare", str(tmp_path), "--set", "explorer.forced_edges=false"]) == 2
    assert "--set is for evaluations" in capsys.readouterr().err


def test_rules_apply_to_ltlx_runs_only(run_dir: Path) -> None:
    import gymnasium as gym

    from ltlx.cli.errors import CliError
    from ltlx.cli.eval_cmd import _apply_rules
    from ltlx.eval.policies import RandomPolicy

    policy = RandomPolicy(gym.spaces.Discrete(4))
    with pytest.raises(CliError, match="is a random run; evaluation rules apply to ltlx runs"):
        _apply_rules(policy, {"eval_epsilon": 0.5}, run_dir)
