"""`ltlx compile` end to end: the JSON shape, jsonl, dot, drawings, and every error path."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ltlx.cli.app import main

pytestmark = pytest.mark.spot
EXAMPLE = "!y U (w & (!j U r))"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_has_exactly_the_documented_shape(capsys) -> None:
    code, out, _ = run(capsys, "compile", EXAMPLE, "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert list(doc) == ["formula", "normalized", "propositions", "automaton", "task_graph"]
    assert doc["propositions"] == ["j", "r", "w", "y"]
    aut = doc["automaton"]
    assert list(aut) == ["num_states", "initial", "accepting", "rejecting", "edges"]
    assert (aut["num_states"], aut["initial"], aut["accepting"], aut["rejecting"]) == (5, 0, [4], [3])
    assert {"src": 0, "dst": 1, "guard": "!j & !r & w & !y", "cubes": [{"j": False, "r": False, "w": True, "y": False}]} in aut["edges"]
    assert len(aut["edges"]) == 15  # self-loops included
    tg = doc["task_graph"]
    assert list(tg) == ["goal_space", "initial", "goal_nodes", "nodes", "edges"]
    assert (tg["goal_space"], tg["initial"], tg["goal_nodes"]) == ("full", 0, [4])
    assert {"id": 0, "label": "true"} in tg["nodes"]
    edge = next(e for e in tg["edges"] if (e["src"], e["dst"]) == (0, 1))
    assert edge["violation"] is False
    assert {"reach": {"w": True, "j": False, "r": False}, "maintain": {"y": False}} in edge["goals"]
    assert all(set(e) == {"src", "dst", "violation", "goals"} for e in tg["edges"])


def test_jsonl_keeps_input_order_and_reports_bad_lines(capsys, tmp_path: Path) -> None:
    src = tmp_path / "formulas.txt"
    src.write_text("F a\n# a comment\nG(a U (!b & F(a W b)))\n\nF (a\n!a U b\n")
    code, out, err = run(capsys, "compile", "--from-file", str(src), "--format", "jsonl")
    rows = [json.loads(line) for line in out.splitlines()]
    assert [r["formula"] for r in rows] == ["F a", "G(a U (!b & F(a W b)))", "F (a", "!a U b"]
    assert "automaton" in rows[0] and "automaton" in rows[3]
    assert "reactivity" in rows[1]["error"] and "cannot parse" in rows[2]["error"]
    assert code == 2 and "2 of 4 formulas failed" in err


def test_table_reports_drops_and_surviving_path(capsys) -> None:
    code, out, _ = run(capsys, "compile", "!a U b", "--goal-space", "reach+maintain_neg")
    assert code == 0 and "path to a goal node survives" in out
    code, out, _ = run(capsys, "compile", "!a U b", "--goal-space", "reach")
    assert code == 0 and "dropped" in out and "no path from the initial node" in out


def test_template_fill_and_env_aliases(capsys) -> None:
    code, out, _ = run(capsys, "compile", "--template", "sequence-2", "--fill", "j,w", "--env", "zones", "--format", "json")
    doc = json.loads(out)
    assert code == 0 and doc["propositions"] == ["J", "W"] and doc["formula"] == "F(j & F(w))"


def test_exclusive_reads_the_goals_one_zone_at_a_time(capsys) -> None:
    argv = ("compile", "--env", "zones", EXAMPLE, "--format", "json")
    code, out, _ = run(capsys, *argv, "--exclusive")
    assert code == 0
    doc = json.loads(out)
    assert doc["task_graph"]["exclusive"] == [["J", "R", "W", "Y"]]
    first = next(e for e in doc["task_graph"]["edges"] if (e["src"], e["dst"]) == (0, 1))
    assert {"reach": {"W": True}, "maintain": {"R": False, "Y": False}} in first["goals"]
    # the automaton, which scores episodes, is Spot's either way
    code, plain, _ = run(capsys, *argv)
    assert json.loads(plain)["automaton"] == doc["automaton"] and "exclusive" not in json.loads(plain)["task_graph"]


def test_dot_output_marks_violation_edges(capsys) -> None:
    code, out, _ = run(capsys, "compile", EXAMPLE, "--format", "dot")
    assert code == 0 and out.startswith("digraph task_graph {")
    assert "n0 -> n3" in out and "style=dashed" in out and "doublecircle" in out


@pytest.mark.parametrize("suffix", [".png", ".svg", ".dot", ".json"])
def test_out_writes_the_file(capsys, tmp_path: Path, suffix: str) -> None:
    target = tmp_path / f"graph{suffix}"
    code, _, err = run(capsys, "compile", EXAMPLE, "--out", str(target))
    assert code == 0 and target.stat().st_size > 100 and f"wrote {target}" in err
    if suffix == ".png":
        assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary file left behind


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compile", "a U (b &"], "cannot parse 'a U (b &'"),
        (["compile", "G(a U (!b & F(a W b)))"], "'G(a U (!b & F(a W b)))' is a reactivity property whose Büchi automaton is neither deterministic nor limit-deterministic; ltlx accepts co-safe formulas"),
        (["compile", "--env", "zones", "F x"], "unknown proposition x; valid propositions of env 'zones': J, R, W, Y"),
        (["compile", "--props", "a,b", "F c"], "unknown proposition c; valid propositions: a, b"),
        (["compile", "--env", "nowhere", "F a"], "unknown environment 'nowhere'"),
        (["compile", "--goal-space", "most", "F a"], "unknown goal space 'most'"),
        (["compile", "--template", "sequence-9", "--fill", "a"], "unknown template 'sequence-9'"),
        (["compile", "--template", "sequence-2", "--fill", "a"], "takes 2 propositions"),
        (["compile", "F a", "--out", "x.gif"], "unsupported file type"),
        (["compile", "--format", "xml", "F a"], "Invalid value for '--format'"),
        (["compile"], "no formula given"),
        (["compile", "--bogus"], "No such option: --bogus"),
        (["compile", "--from-file", "/nonexistent/formulas.txt"], "cannot read /nonexistent/formulas.txt"),
        (["compile", "F a", "G b", "--format", "json"], "use --format jsonl"),
        (["compile", "F a", "--exclusive"], "--exclusive needs --env with exclusive propositions"),
        (["compile", "--env", "minigrid", "F holding_red_key", "--exclusive"], "env 'minigrid' declares no propositions that exclude each other"),
    ],
)
def test_bad_input_gives_one_line_and_exit_code_2(capsys, argv: list[str], message: str) -> None:
    code, out, err = run(capsys, *argv)
    assert code == 2
    error_lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(error_lines) == 1 and message in error_lines[0]
    assert "Traceback" not in err


def test_parse_error_shows_a_caret_under_the_position(capsys) -> None:
    code, _, err = run(capsys, "compile", "F(a &&& b)")
    lines = err.splitlines()
    assert code == 2 and lines[1] == "  F(a &&& b)"
    assert lines[2].index("^") == 2 + len("F(a &&")


def test_console_script_exit_code_without_traceback() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "ltlx.cli.app", "compile", "G(a U (!b & F(a W b)))"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
