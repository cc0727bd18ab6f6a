"""`ltlx.files`: whole files or none, and one-line errors for targets that cannot be written."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.files import OutputPathError, atomic_path, is_temporary, write_csv_atomic, write_text_atomic


def test_a_csv_is_written_whole_with_its_header_and_replaces_the_old_file(tmp_path: Path) -> None:
    out = tmp_path / "deep" / "rows.csv"
    write_csv_atomic(out, ["a", "b"], [{"a": 1, "b": "x,y"}, {"a": 2, "b": ""}])
    assert out.read_text() == 'a,b\n1,"x,y"\n2,\n'
    write_csv_atomic(out, ["a"], [])
    assert out.read_text() == "a\n"
    assert [p.name for p in out.parent.iterdir()] == ["rows.csv"]  # no temporary file left behind


def test_a_failure_inside_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    out = tmp_path / "kept.txt"
    write_text_atomic(out, "old")
    with pytest.raises(RuntimeError), atomic_path(out) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash mid-write")
    assert out.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["kept.txt"]


def test_targets_that_cannot_be_written_are_one_line_errors(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputPathError, match="is a file, not a folder"):
        write_csv_atomic(tmp_path / "file" / "x.csv", ["a"], [])
    with pytest.raises(OutputPathError, match="it is a directory"):
        write_text_atomic(tmp_path, "x")


def test_reading_a_csv_that_lacks_a_required_column_names_it(tmp_path: Path) -> None:
    from ltlx.files import read_csv_rows, write_csv_atomic

    path = tmp_path / "rows.csv"
    write_csv_atomic(path, ["a", "b"], [{"a": 1, "b": 2}])
    assert read_csv_rows(path, ["a"], "demo") == [{"a": "1", "b": "2"}]
    with pytest.raises(ValueError, match=r"rows.csv: not a demo CSV \(no c, d column\)"):
        read_csv_rows(path, ["a", "c", "d"], "demo")


def test_temporary_names_are_those_of_unfinished_atomic_writes(tmp_path: Path) -> None:
    with atomic_path(tmp_path / "metrics.csv") as tmp:
        assert is_temporary(tmp.name)
    assert is_temporary("checkpoint.pt.abc123.tmp")
    assert not any(is_temporary(n) for n in ("metrics.csv", "checkpoint.pt", "toy.step600.csv", "tmp.csv", ".lock"))
