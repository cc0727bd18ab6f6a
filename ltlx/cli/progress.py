"""Progress of long commands (training, evaluation) that reads well on a terminal and in a log.

    with progress_reporter(total, "train zones", console=stderr_console, fields=("success", "hypothesis")) as report:
        for step in ...:
            report(step, {"success": 0.8, "hypothesis": "F a"})

On a terminal: a live rich bar with count, rate, ETA and the latest field values. Anywhere else (a
log file, a pipe, CI): one complete plain line at the start, then at most one every `interval`
seconds, and one at the end — never rich's redraw frames, which turn into garbage in a file:

    train zones: 12,000/50,000 steps (24%) | 118.3 steps/s | ETA 0:05:21 | success 0.80 | hypothesis F a
"""

from __future__ import annotations

import datetime as dt
import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any, Protocol

from rich.console import Console

DEFAULT_INTERVAL_S = 10.0
"""Seconds between plain progress lines: frequent enough to show life, rare enough to keep logs short."""


class Report(Protocol):
    def __call__(self, done: int, values: Mapping[str, Any] | None = None) -> None: ...


def _value(v: Any) -> str:
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.2f}"
    if isinstance(v, int):
        return f"{v:,}"
    return str(v)


def _duration(seconds: float) -> str:
    return "?" if not math.isfinite(seconds) else str(dt.timedelta(seconds=round(seconds)))


def progress_line(
    label: str, done: int, total: int, elapsed: float, values: Mapping[str, Any], fields: Sequence[str], unit: str, start: int = 0
) -> str:
    """One plain progress line: label, done/total, rate, ETA, then the known fields in `fields` order."""
    share = f" ({done / total:.0%})" if total > 0 else ""
    rate = (done - start) / elapsed if elapsed > 0 else math.nan  # a resumed run counts from where it resumed
    eta = (total - done) / rate if rate > 0 and math.isfinite(rate) else math.inf
    speed = f"- {unit}/s" if math.isnan(rate) else f"{rate:,.1f} {unit}/s"
    parts = [f"{label}: {done:,}/{total:,} {unit}{share}", speed, f"ETA {_duration(eta if done < total else 0.0)}"]
    parts += [f"{name} {_value(values[name])}" for name in fields if name in values]
    return " | ".join(parts)


@contextmanager
def progress_reporter(
    total: int,
    label: str,
    *,
    console: Console | None = None,
    fields: Sequence[str] = (),
    unit: str = "steps",
    interval: float = DEFAULT_INTERVAL_S,
    clock: Callable[[], float] = time.monotonic,
    start: int = 0,
    transient: bool = False,
) -> Iterator[Report]:
    """Yield `report(done, values)`; `done` is the absolute count so far, `values` the latest extra fields.
    `start`: the count already done when the command began (a resumed run), left out of the rate.

    The display is rich on a terminal console and plain lines otherwise (see the module docstring);
    `clock` is injectable so tests can drive the interval.
    """
    out = console if console is not None else Console(stderr=True)
    latest: dict[str, Any] = {}
    if out.is_terminal:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        columns = (TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), TextColumn("{task.fields[extra]}"))
        started = clock()
        with Progress(*columns, console=out, transient=transient) as bar:
            task = bar.add_task(label, total=total, completed=start, extra="")

            def report_rich(done: int, values: Mapping[str, Any] | None = None) -> None:
                latest.update(values or {})
                elapsed = clock() - started
                rate = f"{(done - start) / elapsed:,.1f} {unit}/s" if elapsed > 0 else ""
                extra = "  ".join([rate] + [f"{n} {_value(latest[n])}" for n in fields if n in latest])
                bar.update(task, completed=done, extra=extra)

            yield report_rich
        return

    started = clock()
    state = {"done": start, "last": started, "shown": -1}

    def emit() -> None:
        state["shown"] = state["done"]
        line = progress_line(label, state["done"], total, clock() - started, latest, fields, unit, start)
        out.file.write(line + "\n")  # one write per line: a log never holds half a line
        out.file.flush()

    def report_plain(done: int, values: Mapping[str, Any] | None = None) -> None:
        latest.update(values or {})
        state["done"] = done
        now = clock()
        if now - state["last"] >= interval:
            state["last"] = now
            emit()

    emit()
    try:
        yield report_plain
    finally:
        if state["shown"] != state["done"]:
            emit()
