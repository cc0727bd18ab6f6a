"""`ltlx inspect FORMULA --run RUN_DIR`: tables of plausibility, values, weights, pruning, the path; a drawing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ltlx.cli.app import main
from tests.cli.toy_run import train_tiny_toy

pytestmark = pytest.mark.spot


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return train_tiny_toy(tmp_path_factory.mktemp("inspect") / "run")


def test_inspect_shows_goals_edges_pruning_and_the_path(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("COLUMNS", "220")  # rich wraps tables to the terminal width
    out = tmp_path / "graph.png"
    code = main(["inspect", "!c U (a & (!c U b))", "--run", str(run_dir), "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "reach(a)" in text and "plausible" in text and "max V_seek" in text
    assert "pruned: condition a & b & !c never observed" in text  # a and b are different cells
    assert "violation edge" in text and "planned path: " in text and "0 → 2 → 3" in text
    assert out.is_file() and out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["inspect", "F x"], "unknown proposition x"),
        (["inspect", "G(a U (!b & F(a W b)))"], "neither deterministic nor limit-deterministic"),
        (["inspect", "F a", "--out", "g.gif"], "unsupported file type"),
    ],
)
def test_inspect_errors(run_dir: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    code = main([*argv, "--run", str(run_dir)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err


def test_inspect_needs_a_run_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", "F a", "--run", str(tmp_path)]) == 2
    assert "is not a run folder" in capsys.readouterr().err


def test_inspect_json_and_uncut_piped_tables(run_dir: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    monkeypatch.delenv("COLUMNS", raising=False)  # a pipe of unknown width: nothing may be cut
    assert main(["inspect", "!c U (a & (!c U b))", "--run", str(run_dir)]) == 0
    text = capsys.readouterr().out
    assert "…" not in text and "max V_seek" in text
    assert main(["inspect", "!c U (a & (!c U b))", "--run", str(run_dir), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["plan"]["nodes"] == [0, 2, 3] and report["step"] > 0
    assert any(e["status"] == "violation" for e in report["edges"])
    assert any(e["status"].startswith("pruned: condition a & b & !c never observed") for e in report["edges"])
    assert {"goal", "plausible", "novelty", "unsampled"} <= set(report["goals"][0])


def test_inspect_plans_an_infinite_formula_as_a_lasso(run_dir: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "220")
    assert main(["inspect", "FG a & G !c", "--run", str(run_dir), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert any(e["status"] == "epsilon" for e in report["edges"])
    assert any(e["src"] == e["dst"] and e["goal"] == "maintain(a & !c)" for e in report["edges"])  # the stay, valued
    plan = report["plan"]
    assert plan is not None and plan["loop"] is not None and plan["steps"][-1]["goal"] == "maintain(a & !c)"


def test_a_trained_explorer_pursues_infinite_tasks_in_eval(run_dir: Path) -> None:
    from ltlx.config.schema import SuiteTask, TaskSuite
    from ltlx.eval.evaluate import evaluate_suite
    from ltlx.explorer.policy import load_task_policy

    policy = load_task_policy(run_dir)
    tasks = (SuiteTask(name="patrol", formula="GF a & GF b & G !c", layout_seed=3), SuiteTask(name="stay", formula="FG a", layout_seed=4))
    suite = TaskSuite(name="toy-inf", description="", env="toy", gamma=0.99, tasks=tasks)
    rows = evaluate_suite(policy, suite, episodes=2, seed=0, num_envs=2)
    assert all(r.accepting_visits is not None and r.rejecting_sink is not None for r in rows)
    assert all(r.steps == 50 or r.rejecting_sink for r in rows)  # the toy grid's horizon, or a rejecting sink
    assert all(policy.envs[i].pursuit.plan is not None for i in policy.envs)


def test_inspect_plans_a_three_letter_patrol_through_its_forced_exits(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Every exit of the accepting node of GF a & GF b & GF c needs two letters at once (Table 1):
    # pruned, yet the automaton takes the right one by itself on the letter it is entered with.
    assert main(["inspect", "GF a & GF b & GF c", "--run", str(run_dir), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    plan = report["plan"]
    assert plan is not None and plan["loop"] is not None
    cycle = plan["steps"][plan["loop"] :]
    assert [s["goal"].split(")")[0] for s in cycle] == ["reach(!a", "reach(a & !b", "reach(b & !c", "reach(c"]
    assert cycle[0]["weight"] == 0.0 and cycle[0]["goal"].endswith("maintain(b & c)")  # the forced exit, pruned by its goal
    assert all(s["weight"] > 0 for s in cycle[1:])


def test_inspect_at_a_state_gives_the_novelty_a_from_state_run_draws_by(tmp_path: Path, run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ltlx.explorer.policy import POLICY_NAME, load_explorer

    here_run = train_tiny_toy(tmp_path / "run", "explorer.novelty=from-state")
    assert main(["inspect", "F(a & F b)", "--run", str(here_run), "--at", "a", "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    explorer, _ = load_explorer(here_run / POLICY_NAME)
    expected = explorer.tracker.novelty_at(explorer.labels.row({"a"}))
    holds = explorer.tracker.achieved(explorer.labels.row({"a"}))
    for row in report["goals"]:
        k = next(i for i, g in enumerate(explorer.tracker.goals) if str(g) == row["goal"])
        assert row["novelty_at"] == pytest.approx(expected[k]) and row["holds_at"] == bool(holds[k])
    assert any(row["novelty_at"] != pytest.approx(row["novelty"]) for row in report["goals"])  # counted from {a}, not everywhere
    assert {row["goal"]: row["holds_at"] for row in report["goals"]}["reach(a)"]
    assert main(["inspect", "F(a & F b)", "--run", str(here_run), "--at", ""]) == 0
    assert "novelty at {}" in capsys.readouterr().out
    for run, at, message in ((here_run, "a,x", "--at: unknown proposition x"), (run_dir, "a", "needs a run trained with explorer.novelty: from-state")):
        assert main(["inspect", "F a", "--run", str(run), "--at", at]) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1

