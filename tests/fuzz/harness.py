"""Running the real CLI on bad input and checking the one thing every case must show: a clean exit
code, exactly one `error:` line on stderr and no traceback."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from dataclasses import dataclass

import pytest

from ltlx.cli.app import main


@dataclass(frozen=True)
class Outcome:
    code: int
    out: str
    err: str


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> Outcome:
    """`ltlx ARGS` in this process."""
    capsys.readouterr()
    code = main(args)
    captured = capsys.readouterr()
    return Outcome(code, captured.out, captured.err)


def run_cli_capped(args: list[str], memory_mb: int = 2048, timeout: float = 60.0, env: dict[str, str] | None = None) -> Outcome:
    """`ltlx ARGS` in a child process with an address-space cap, for inputs that once blew up."""

    def cap() -> None:
        limit = memory_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    proc = subprocess.run(
        [sys.executable, "-c", "import sys; from ltlx.cli.app import main; sys.exit(main(sys.argv[1:]))", *args],
        capture_output=True, timeout=timeout, preexec_fn=cap, env={**os.environ, "MPLBACKEND": "Agg", **(env or {})},
    )  # fmt: skip
    return Outcome(proc.returncode, proc.stdout.decode(errors="replace"), proc.stderr.decode(errors="replace"))


def assert_clean_error(result: Outcome, *, code: int = 2, mentions: str | None = None) -> None:
    """Exit `code`, exactly one `error:` line, no traceback, and the line mentions `mentions`."""
    assert "Traceback" not in result.err, result.err[-2000:]
    assert result.code == code, (result.code, result.err[-2000:])
    errors = [line for line in result.err.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, result.err[-2000:]
    if mentions is not None:
        assert mentions in errors[0], errors[0]
