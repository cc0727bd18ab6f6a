"""Benchmark: what `ltlx sweep` adds to the trials it runs on the local backend.

    python3 benchmarks/sweep_overhead.py --trials 4 --steps 10000

Runs `ltlx sweep toy --seeds 0-(N-1) --steps S --jobs 1` (one trial at a time, so the sweep's wall
time is its trials' plus what the sweep itself spends) as a subprocess, stamping each of its
progress lines on arrival, then reads the trials' own wall times from the status table:

* overhead = sweep wall − Σ trial process wall, split into start-up (command start to the first
  trial's start: imports, the grid's resolution, the record), scheduling (a trial's end to the next
  one's start: bookkeeping, status writes) and the comparison (the last trial's end to the command's
  end: curve copies, compare.csv, the figure, table.md);
* per-trial overhead = scheduling per gap + (start-up + comparison) / N, as a share of the mean
  trial wall time (the target: under 2 %).

With `--direct` the same N `ltlx train` commands (read from the trials' logs) also run one after
another without the sweep, an independent check (noisy on a shared machine: trial times vary by
more than the overhead).
"""

from __future__ import annotations

import argparse
import csv
import platform
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ENTRY = "from ltlx.cli.app import run; run()"


def run_sweep(out: Path, trials: int, steps: int) -> tuple[float, list[tuple[float, str]]]:
    """(wall seconds, [(seconds since start, stderr line)]) of one sweep."""
    argv = [sys.executable, "-c", ENTRY, "sweep", "toy", "--seeds", f"0-{trials - 1}", "--steps", str(steps), "--jobs", "1",
            "--reference-episodes", "0", "--out", str(out)]  # fmt: skip
    lines: list[tuple[float, str]] = []
    start = time.perf_counter()
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def read() -> None:
        assert process.stderr is not None
        for line in process.stderr:
            lines.append((time.perf_counter() - start, line.rstrip("\n")))

    reader = threading.Thread(target=read)
    reader.start()
    code = process.wait()
    wall = time.perf_counter() - start
    reader.join()
    if code != 0:
        sys.exit(f"the sweep failed (exit code {code}):\n" + "\n".join(line for _, line in lines[-20:]))
    return wall, lines


def events(lines: list[tuple[float, str]], what: str) -> list[float]:
    pattern = re.compile(rf"^sweep: toy_seed\d+ {what}\b")
    return [t for t, line in lines if pattern.match(line)]


def trial_walls(out: Path) -> list[float]:
    with open(out / "status.csv", newline="") as fh:
        return [float(row["wall_s"]) for row in csv.DictReader(fh) if row["kind"] == "train"]


def direct_walls(out: Path) -> list[float]:
    """Each trial's first `ltlx train` command, run again by itself into a fresh folder."""
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for log in sorted((out / "logs").glob("toy_seed*.log")):
            command = log.read_text().splitlines()[0].split("$ ltlx ", 1)[1].split()
            at = command.index("--results")
            command[at + 1] = str(Path(tmp) / log.stem)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-c", ENTRY, *command], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            walls.append(time.perf_counter() - start)
    return walls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--steps", type=int, default=10_000, help="env steps per toy trial")
    parser.add_argument("--direct", action="store_true", help="also time the same trials as plain `ltlx train` commands")
    parser.add_argument("--out", type=Path, default=None, help="sweep folder (default: a temporary one)")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "sweep"
        wall, lines = run_sweep(out, args.trials, args.steps)
        walls = trial_walls(out)
        started, finished = events(lines, "started"), events(lines, "finished")
        assert len(walls) == len(started) == len(finished) == args.trials, (walls, started, finished)
        startup = started[0]
        gaps = [b - a for a, b in zip(finished[:-1], started[1:], strict=True)]
        comparison = wall - finished[-1]
        overhead = wall - sum(walls)
        mean_trial = sum(walls) / len(walls)
        per_gap = sum(gaps) / len(gaps) if gaps else 0.0
        per_trial = overhead / args.trials
        print(f"machine: {platform.node()} ({platform.processor() or platform.machine()}), python {platform.python_version()}")
        print(f"sweep: {args.trials} toy trials x {args.steps:,} steps, --jobs 1: {wall:.1f} s wall; trials {sum(walls):.1f} s "
              f"(mean {mean_trial:.1f} s)")  # fmt: skip
        rest = overhead - startup - sum(gaps) - comparison  # between the sweep's events and its processes' own start and exit
        print(f"overhead: {overhead:.2f} s in all = start-up {startup:.2f} s + scheduling {sum(gaps):.2f} s "
              f"({per_gap * 1000:.0f} ms per gap) + comparison {comparison:.2f} s + {rest:.2f} s around the processes")  # fmt: skip
        print(f"per trial: {per_trial:.2f} s = {100 * per_trial / mean_trial:.2f} % of a trial's wall time "
              f"(scheduling alone: {100 * per_gap / mean_trial:.3f} %)")  # fmt: skip
        if args.direct:
            direct = direct_walls(out)
            print(f"direct: the same {len(direct)} `ltlx train` commands one after another: {sum(direct):.1f} s "
                  f"(the sweep took {100 * (wall / sum(direct) - 1):+.1f} %)")  # fmt: skip


if __name__ == "__main__":
    main()
