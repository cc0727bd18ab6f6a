"""Progress in logs: plain whole lines at a steady interval (fake clock); a rich bar on a terminal."""

from __future__ import annotations

import io

from rich.console import Console

from ltlx.cli.progress import progress_line, progress_reporter


class FakeClock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_plain_lines_at_the_interval_with_rate_eta_and_fields() -> None:
    buf, clock = io.StringIO(), FakeClock()
    out = Console(file=buf, force_terminal=False)
    with progress_reporter(1000, "train toy", console=out, fields=("success", "hypothesis"), interval=10.0, clock=clock) as report:
        for step in range(1, 1001):
            clock.t += 0.0625  # 16 steps/s (exact in binary): 62.5 s in all
            report(step, {"success": step / 1000, "hypothesis": "F a"} if step % 100 == 0 else None)
    lines = buf.getvalue().splitlines()
    assert lines[0] == "train toy: 0/1,000 steps (0%) | - steps/s | ETA ?"
    assert len(lines) == 1 + 6 + 1  # the start, one per 10 s of 62.5 s, the end
    assert lines[1] == "train toy: 160/1,000 steps (16%) | 16.0 steps/s | ETA 0:00:52 | success 0.10 | hypothesis F a"
    assert lines[-1] == "train toy: 1,000/1,000 steps (100%) | 16.0 steps/s | ETA 0:00:00 | success 1.00 | hypothesis F a"
    assert "\x1b" not in buf.getvalue() and "\r" not in buf.getvalue()


def test_quiet_stretches_print_nothing_between_intervals() -> None:
    buf, clock = io.StringIO(), FakeClock()
    with progress_reporter(10, "eval", console=Console(file=buf), unit="episodes", interval=10.0, clock=clock) as report:
        for k in range(1, 10):
            clock.t += 1.0
            report(k)
    assert len(buf.getvalue().splitlines()) == 2  # start and end only: 9 s never reached the interval
    assert buf.getvalue().splitlines()[-1].startswith("eval: 9/10 episodes (90%) | 1.0 episodes/s | ETA 0:00:01")


def test_fields_appear_only_once_known_and_in_the_given_order() -> None:
    line = progress_line("x", 5, 10, 5.0, {"hypothesis": "F b", "success": 0.5, "other": 1}, ("success", "hypothesis"), "steps")
    assert line == "x: 5/10 steps (50%) | 1.0 steps/s | ETA 0:00:05 | success 0.50 | hypothesis F b"
    assert progress_line("x", 0, 10, 0.0, {}, ("success",), "steps") == "x: 0/10 steps (0%) | - steps/s | ETA ?"


def test_a_terminal_gets_the_rich_bar_with_the_fields() -> None:
    buf, clock = io.StringIO(), FakeClock()
    out = Console(file=buf, force_terminal=True, width=150, color_system=None)
    with progress_reporter(4, "eval toy", console=out, fields=("success",), clock=clock) as report:
        clock.t += 2.0
        report(4, {"success": 0.75})
    text = buf.getvalue()
    assert "eval toy" in text and "4/4" in text and "success 0.75" in text and "2.0 steps/s" in text


def test_a_resumed_run_counts_its_rate_from_where_it_resumed() -> None:
    buf, clock = io.StringIO(), FakeClock()
    with progress_reporter(1000, "train toy", console=Console(file=buf, force_terminal=False), interval=10.0, clock=clock, start=600) as report:
        for step in range(601, 1001):
            clock.t += 0.0625
            report(step)
    lines = buf.getvalue().splitlines()
    assert lines[0] == "train toy: 600/1,000 steps (60%) | - steps/s | ETA ?"
    assert lines[1] == "train toy: 760/1,000 steps (76%) | 16.0 steps/s | ETA 0:00:15"
