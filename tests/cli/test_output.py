"""Output that fits its destination: folded cells on narrow terminals, whole lines in pipes, JSON."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import pytest
from rich.console import Console

from ltlx.cli.app import main
from ltlx.cli.output import console, emit_report, print_json, table

LONG = "zones-ltl2action-with-a-very-long-experiment-name"


def test_a_narrow_terminal_folds_cells_instead_of_cutting_them() -> None:
    t = table("experiments", ("name",))
    t.add_row(LONG)
    buf = io.StringIO()
    Console(file=buf, width=20, force_terminal=True, color_system=None).print(t)
    lines = buf.getvalue().splitlines()
    assert "…" not in buf.getvalue() and max(len(line) for line in lines) <= 20
    cells = [line.strip("│ ") for line in lines if line.startswith("│")]
    assert len(cells) > 1 and "".join(cells) == LONG  # folded onto several lines, nothing lost


def test_off_a_terminal_rows_are_whole_and_unstyled(capsys) -> None:
    out = console()  # capsys' stdout is not a terminal
    t = table("t", ("name", "description"))
    t.add_row(LONG, "x" * 300)
    out.print(t)
    out.print("[red]plain[/red]")
    text = capsys.readouterr().out
    assert "…" not in text and "\x1b[" not in text
    assert any(LONG in line and "x" * 300 in line for line in text.splitlines())
    assert "plain" in text


def test_print_json_writes_null_for_non_finite_numbers(capsys) -> None:
    print_json({"a": math.nan, "b": [1.5, math.inf], "c": "é"})
    assert json.loads(capsys.readouterr().out) == {"a": None, "b": [1.5, None], "c": "é"}


def test_experiments_listing_in_a_pipe_and_as_json(capsys) -> None:
    assert main(["experiments"]) == 0
    text = capsys.readouterr().out
    assert "…" not in text
    line = next(line for line in text.splitlines() if "zones-ltl2action" in line)
    assert "built-in" in line and "Until_1_2_1_1" in line  # the whole description, and the source
    assert main(["experiments", "--format", "json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    names = {e["name"]: e for e in listing["experiments"]}
    assert names["toy"]["source"] == "built-in" and names["toy"]["eval_suite"] == "toy"
    assert {s["name"] for s in listing["suites"]} >= {"avoidance", "toy"}
    assert main(["experiments", "toy", "--format", "json", "--set", "seed=9"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["source"] == "built-in" and shown["entry"]["seed"] == 9


def test_a_user_entry_says_where_it_came_from(capsys, tmp_path, monkeypatch) -> None:
    (tmp_path / "experiments").mkdir()
    (tmp_path / "experiments" / "mine.yaml").write_text(
        "experiments:\n  toy:\n    description: mine\n    method: ltlx\n    env: {name: toy}\n    total_steps: 5\n"
    )
    monkeypatch.delenv("LTLX_EXPERIMENTS", raising=False)
    monkeypatch.chdir(tmp_path)
    assert main(["experiments", "--format", "json"]) == 0
    names = {e["name"]: e for e in json.loads(capsys.readouterr().out)["experiments"]}
    assert names["toy"]["source"] == str(tmp_path / "experiments" / "mine.yaml") and names["toy"]["steps"] == 5
    assert names["zones"]["source"] == "built-in"


def test_help_keeps_paragraphs_and_is_not_cut_in_a_pipe(capsys) -> None:
    assert main(["eval", "--help"]) == 0
    text = capsys.readouterr().out
    assert "…" not in text
    assert "Every episode: compile the task formula for the env, let the policy plan and pursue it, and score it" in text


def test_a_report_is_saved_then_printed_and_bad_input_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "table.md"
    assert emit_report(lambda: "| a |\n", out) == 0
    assert capsys.readouterr().out == "| a |\n" and out.read_text() == "| a |\n"

    def bad() -> str:
        raise ValueError("two files have the same training seed")

    assert emit_report(bad, tmp_path / "never.md") == 2
    captured = capsys.readouterr()
    assert captured.err == "error: two files have the same training seed\n" and captured.out == ""
    assert not (tmp_path / "never.md").exists()
    # a report that cannot be saved is an error, and nothing is printed as if it had been
    assert emit_report(lambda: "x", out / "t.md") == 2  # under a file, not a folder
    assert capsys.readouterr().out == ""
