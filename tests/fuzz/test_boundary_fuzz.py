"""The error boundary itself, and bad `--out` paths: one line, the right exit code, no leftovers."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import ltlx.cli.compile_cmd as compile_cmd
from tests.fuzz.harness import assert_clean_error, run_cli


def _bad_out_paths(tmp_path: Path) -> list[tuple[Path, str]]:
    (tmp_path / "plain").write_text("x")
    (tmp_path / "folder.json").mkdir()
    return [
        (Path("/proc/ltlx-fuzz/g.json"), "cannot write /proc/ltlx-fuzz/g.json"),
        (tmp_path / "folder.json", "is a directory"),
        (tmp_path / "plain" / "g.dot", "is a file, not a folder"),
        (Path("/sys/g.json"), "cannot write /sys/g.json"),
    ]


@pytest.mark.spot
def test_bad_out_paths_are_one_error_and_leave_no_temp_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for out, mentions in _bad_out_paths(tmp_path):
        assert_clean_error(run_cli(["compile", "F a", "--out", str(out)], capsys), mentions=mentions)
    assert not [p for p in tmp_path.rglob("*") if ".tmp" in p.name]


def test_internal_error_is_one_line_with_a_saved_traceback(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def broken(*_: object) -> None:
        raise ZeroDivisionError("planted")

    monkeypatch.delenv("LTLX_DEBUG", raising=False)
    monkeypatch.setattr(compile_cmd, "_formulas", broken)
    result = run_cli(["compile", "F a"], capsys)
    assert result.code == 1 and "Traceback" not in result.err and len(result.err.splitlines()) == 1
    saved = Path(result.err.split("full traceback in ")[1].split(" ")[0])
    assert "ZeroDivisionError: planted" in saved.read_text() and "Traceback" in saved.read_text()
    saved.unlink()
    monkeypatch.setenv("LTLX_DEBUG", "1")
    assert "Traceback" in run_cli(["compile", "F a"], capsys).err
    monkeypatch.delenv("LTLX_DEBUG")
    assert "Traceback" in run_cli(["--debug", "compile", "F a"], capsys).err


@pytest.mark.spot
def test_closed_stdout_pipe_ends_quietly() -> None:
    code = "import sys; from ltlx.cli.app import main; sys.exit(main(sys.argv[1:]))"
    many = [f"F p{i}" for i in range(40)]
    proc = subprocess.Popen([sys.executable, "-c", code, "compile", *many], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert err == ""
