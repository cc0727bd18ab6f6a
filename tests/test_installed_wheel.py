"""After a plain, non-editable install, every subcommand works from any directory (slow: builds a wheel)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_installed_wheel_runs_the_readme_commands_from_an_empty_directory(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "newcomer.py"), "--keep", str(tmp_path)],
                         capture_output=True, text=True, timeout=1500)  # fmt: skip
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert "0 failure(s)" in out.stdout and "ok   ltlx train toy --steps 2000 exits 0" in out.stdout
    assert "ok   run.json records the version and git: null" in out.stdout
