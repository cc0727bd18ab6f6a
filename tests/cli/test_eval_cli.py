"""`ltlx eval`: CSV rows per episode, summary table, defaults, comparisons, one-line errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.cli.app import main
from ltlx.config.run_dir import create_run_dir
from ltlx.config.schema import EnvConfig, ExperimentConfig
from ltlx.eval.results_csv import COLUMNS, read_eval_csv
from tests.cli.eval_registry import private_registry


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    return private_registry(tmp_path, monkeypatch)


def test_eval_oracle_writes_one_row_per_episode_and_a_summary(registry: Path, tmp_path: Path, capsys) -> None:
    assert main(["eval", "--tasks", "toy", "--method", "oracle", "--episodes", "2", "--num-envs", "4"]) == 0
    out = capsys.readouterr().out
    path = Path(out.strip().splitlines()[-1])
    assert path == Path("results/eval/toy/oracle-seed0.csv")
    df = read_eval_csv(tmp_path / path)
    assert list(df.columns) == list(COLUMNS) and len(df) == 16
    assert df["success"].all() and sorted(df["episode"]) == list(range(16))
    assert (df.groupby("task").size() == 2).all()
    assert "overall" in out and "1.000" in out and "Wilson" in out
    # Running again keeps the rows (same keys), it does not duplicate them.
    assert main(["eval", "--tasks", "toy", "--method", "oracle", "--episodes", "2"]) == 0
    assert "16 of 16 rows were already in" in capsys.readouterr().err
    assert len(read_eval_csv(tmp_path / path)) == 16


def test_eval_is_deterministic_for_a_fixed_seed(registry: Path, tmp_path: Path) -> None:
    for name, seed in (("a.csv", "3"), ("b.csv", "3"), ("c.csv", "4")):
        assert main(["eval", "--tasks", "toy", "--method", "random", "-n", "3", "--seed", seed, "--out", name]) == 0
    a, b, c = (read_eval_csv(tmp_path / n).sort_values("episode").reset_index(drop=True) for n in ("a.csv", "b.csv", "c.csv"))
    assert a.equals(b)
    assert not a[["success", "violation", "steps"]].equals(c[["success", "violation", "steps"]])


def test_compare_shows_methods_side_by_side_with_published_rows(registry: Path, tmp_path: Path, capsys) -> None:
    assert main(["eval", "--tasks", "toy", "--method", "oracle", "-n", "1"]) == 0
    assert main(["eval", "--tasks", "toy", "--method", "random", "-n", "1"]) == 0
    capsys.readouterr()
    assert main(["eval", "--compare", "results/eval/toy", "--out", "cmp.csv"]) == 0
    out = capsys.readouterr().out
    assert "oracle" in out and "random" in out and "matched env-step budgets" in out
    table = (tmp_path / "cmp.csv").read_text().splitlines()
    assert table[0].startswith("method,budget,evaluated_at") and len(table) == 3


def test_published_numbers_are_shown_for_the_deepltl_suite(registry: Path, capsys) -> None:
    from ltlx.cli.eval_cmd import _print_published
    from ltlx.config.registry import load_registry
    from rich.console import Console

    console = Console(width=200, highlight=False)
    _print_published(console, load_registry().suite("deepltl-finite"))
    out = capsys.readouterr().out
    assert "DeepLTL (published)" in out and "GCRL-LTL (published)" in out and "not ltlx runs" in out


def _run_dir(results: Path, method: str) -> Path:
    config = ExperimentConfig(name="toy-eval", description="d", method=method, env=EnvConfig(name="toy"), total_steps=10)
    return create_run_dir(results, config, argv=["test"])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["eval", "--tasks", "nope", "--method", "oracle"], "unknown task suite 'nope'"),
        (["eval", "--method", "oracle"], "--tasks SUITE is required"),
        (["eval", "--tasks", "minigrid-unlock", "--method", "oracle"], "solves the toy grid and ZoneEnv"),
        (["eval", "--tasks", "toy"], "'toy-eval' or 'toy-ltl2action' or 'toy-protogoal' under results/runs"),
        (["eval", "--tasks", "chain"], "no experiment evaluates on suite 'chain'"),
        (["eval", "--tasks", "toy", "--run", "."], "is not a run folder"),
        (["eval", "--compare"], "--compare needs RUN_DIR or CSV arguments"),
        (["eval", "stray", "--tasks", "toy"], "unexpected argument 'stray'"),
    ],
)
def test_bad_input_is_one_line(registry: Path, capsys, argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and message in err and "Traceback" not in err


def test_newest_run_without_a_loader_is_a_clear_error(registry: Path, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    from ltlx.eval import loaders

    # every method has a loader now; unregister one to exercise the error
    monkeypatch.setattr(loaders, "_RUN_LOADERS", {k: v for k, v in loaders._RUN_LOADERS.items() if k != "protogoal"})
    run = _run_dir(tmp_path / "results", "protogoal")
    assert main(["eval", "--tasks", "toy"]) == 2
    err = capsys.readouterr().err
    assert run.name in err
    assert "method 'protogoal', which has no policy loader yet" in err
