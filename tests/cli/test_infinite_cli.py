"""The CLI on infinite-horizon tasks: compile shows accepting cycles and lassos, eval writes the
two extra columns and accepting visits, compare and plot use them, errors stay one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ltlx.cli.app import main
from ltlx.eval.results_csv import ALL_COLUMNS, COLUMNS, read_eval_csv
from tests.cli.eval_registry import private_registry

pytestmark = pytest.mark.spot


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    return private_registry(tmp_path, monkeypatch)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_compile_table_shows_accepting_nodes_stays_and_the_lasso(capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "200")
    code, out, _ = run(capsys, "compile", "FG y & G !j", "--env", "zones")
    assert code == 0
    assert "limit-deterministic Büchi with ε-jumps" in out and "accepting (Büchi)" in out and "ε (the policy's jump)" in out
    assert "stay, accepting cycle" in out and "lasso survives: prefix" in out and "round and round" in out


def test_compile_json_of_an_infinite_formula(capsys) -> None:
    code, out, _ = run(capsys, "compile", "GF j & GF w & G !y", "--env", "zones", "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["automaton"]["acceptance"] == "buchi" and data["task_graph"]["accepting_nodes"]
    assert {"epsilon", "stay", "accepting_cycle"} <= set(data["task_graph"]["edges"][0])


def test_compile_draws_an_infinite_task_graph(capsys, tmp_path: Path) -> None:
    out = tmp_path / "tg.png"
    code, _, err = run(capsys, "compile", "FG a & F(b & F c)", "--out", str(out))
    assert code == 0 and out.stat().st_size > 10_000 and "wrote" in err


def test_unsupported_formula_is_one_line_naming_its_class(capsys) -> None:
    code, out, err = run(capsys, "compile", "G(a U (!b & F(a W b)))")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("error: 'G(a U (!b & F(a W b)))' is a reactivity property whose Büchi automaton is neither")


def test_eval_infinite_suite_writes_visits_and_compare_and_plot_use_them(registry: Path, tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("COLUMNS", "200")
    for method in ("oracle", "random"):
        code, out, _ = run(capsys, "eval", "--tasks", "deepltl-infinite", "--method", method, "-n", "1", "--max-steps", "150", "--per-task")
        assert code == 0 and "accepting visits" in out and "rejecting sink rate" in out
    assert "DeepLTL (published)" in out and "562.812" in out  # FG blue, per task: scales differ too much to average
    oracle = read_eval_csv(tmp_path / "results/eval/deepltl-infinite/oracle-seed0.csv")
    assert list(oracle.columns) == list(ALL_COLUMNS) and len(oracle) == 6 and (oracle["steps"] == 150).all()
    assert oracle["accepting_visits"].notna().all() and oracle.set_index("task").loc["deepltl-infinite-3", "accepting_visits"] > 20
    header = (tmp_path / "results/eval/deepltl-infinite/oracle-seed0.csv").read_text().splitlines()[0]
    assert header.split(",")[: len(COLUMNS)] == list(COLUMNS)
    code, out, _ = run(capsys, "eval", "--compare", "results/eval/deepltl-infinite", "--no-published", "--out", "cmp.csv")
    assert code == 0 and "accepting visits" in out
    assert "accepting_visits" in (tmp_path / "cmp.csv").read_text().splitlines()[0]
    code, out, _ = run(capsys, "plot", "results/eval/deepltl-infinite", "--out", "fig.png")
    assert code == 0 and (tmp_path / "fig.png").stat().st_size > 10_000


def test_eval_json_carries_the_visits(registry: Path, capsys) -> None:
    code, out, _ = run(capsys, "eval", "--tasks", "deepltl-infinite", "--method", "random", "-n", "1", "--max-steps", "20", "--format", "json")
    data = json.loads(out)
    assert code == 0 and "accepting_visits" in data["evaluations"][0]["overall"]
    assert {r["suite_task"] for r in data["published"]} == {f"deepltl-infinite-{k}" for k in range(1, 7)}


def test_plot_accepting_visits_needs_infinite_rows(registry: Path, capsys) -> None:
    assert main(["eval", "--tasks", "toy", "--method", "oracle", "-n", "1"]) == 0
    capsys.readouterr()
    code, _, err = run(capsys, "plot", "results/eval/toy", "--metric", "accepting_visits", "--out", "f.png")
    assert code == 2 and "infinite-horizon episodes" in err
