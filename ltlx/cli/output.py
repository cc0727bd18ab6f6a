"""Command output that fits where it goes: rich tables on a terminal, plain uncut text in pipes and
files, JSON on request. Every command prints its tables through here.

On a terminal, columns fold long cells onto more lines instead of cutting them with `…`. When stdout
is not a terminal (`| grep`, `> file`, a log), rich writes no colours or styles and the width is
effectively unlimited, so every cell is printed whole on one line.
"""

from __future__ import annotations

import enum
import json
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TextIO

from rich.console import Console
from rich.table import Table

from ltlx.files import write_text_atomic

PIPE_WIDTH = 10_000
"""Console width when not on a terminal: wide enough that no table cell is ever wrapped or cut."""

HELP_PIPE_WIDTH = 120
"""`--help` width when not on a terminal (typer's rich help would otherwise cut at 80 columns)."""


class OutputFormat(str, enum.Enum):
    table = "table"
    json = "json"


def is_terminal(stream: TextIO | None = None) -> bool:
    stream = sys.stdout if stream is None else stream
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # closed or not a real file
        return False


def console(stderr: bool = False) -> Console:
    """A console for stdout (or stderr) that styles and folds on a terminal and prints plainly elsewhere."""
    stream = sys.stderr if stderr else sys.stdout
    if is_terminal(stream):
        return Console(file=stream, highlight=False)
    return Console(file=stream, highlight=False, width=PIPE_WIDTH, no_color=True, soft_wrap=True)


def table(title: str, columns: Iterable[str], right: Iterable[str] = ()) -> Table:
    """A table whose cells fold instead of being cut; columns named in `right` are right-aligned."""
    aligned = set(right)
    t = Table(title=title, title_justify="left")
    for name in columns:
        t.add_column(name, justify="right" if name in aligned else "left", overflow="fold")
    return t


def print_json(data: Any) -> None:
    """One JSON document on stdout (non-finite floats become null, so any JSON reader accepts it)."""
    print(json.dumps(_finite(data), ensure_ascii=False))


def _finite(data: Any) -> Any:
    if isinstance(data, float) and (data != data or data in (float("inf"), float("-inf"))):
        return None
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [_finite(v) for v in data]
    return data


def fit_help_to_destination() -> None:
    """Give typer's `--help` a wide console when stdout is not a terminal, so option help is not cut."""
    if not is_terminal():
        import typer.rich_utils

        typer.rich_utils.MAX_WIDTH = HELP_PIPE_WIDTH


def emit_report(build: Callable[[], str], out: Path | None = None) -> int:
    """A report command's output and exit code: the text `build()` returns, written to `out` (if
    given, atomically and before printing, so a report that could not be saved is an error) and
    printed. Bad input — an unreadable file, a value `build` rejects — is one line on stderr and
    exit code 2, never a traceback."""
    try:
        text = build()
        if out is not None:
            write_text_atomic(out, text)
    except (OSError, ValueError, KeyError) as err:  # pandas' ParserError is a ValueError
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(text, end="")
    return 0
