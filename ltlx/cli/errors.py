"""Turning bad input into one clear line on stderr and exit code 2 — never a traceback."""

from __future__ import annotations

import sys

from rich.console import Console

EXIT_BAD_INPUT = 2
stderr = Console(stderr=True, highlight=False, soft_wrap=True)


class CliError(Exception):
    """Bad input: `message` is printed as one line; `detail` lines (e.g. a caret) may follow."""

    def __init__(self, message: str, detail: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.message, self.detail = message, detail


def report(err: CliError) -> None:
    print(f"error: {err.message}", file=sys.stderr)
    for line in err.detail:
        print(line, file=sys.stderr)
