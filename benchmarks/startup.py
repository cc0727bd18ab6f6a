"""Whole-process start-up of the `ltlx` CLI: `--help`, each subcommand's `--help`, one compile.

Every figure is the median over --repeats fresh processes (interpreter start, imports, work,
exit) of the wall time, as a user at a shell sees it, and of the CPU time (user + system, the
process and its children), which other jobs on a shared machine disturb less; `python -c pass`
is the floor. As for an installed
package, modules load from cached bytecode: one untimed run first writes it, with
PYTHONDONTWRITEBYTECODE (set on the dev machines) removed. Targets: `ltlx --help` <= 0.5 s. The batch-compile comparison against a bare Spot script is `benchmarks/compile.py --process`.

    python benchmarks/startup.py [--repeats 7] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

COMMANDS = ("compile", "train", "eval", "experiments", "inspect", "plot")


def ltlx_argv() -> list[str]:
    """The installed console script next to this interpreter, else the module entry point."""
    script = Path(sys.executable).with_name("ltlx")
    return [str(script)] if script.exists() else [sys.executable, "-m", "ltlx.cli.app"]


def process_median(argv: list[str], repeats: int) -> tuple[float, float]:
    """Median (wall, CPU) seconds of `repeats` runs of `argv` after one untimed run; output
    discarded, a failed run is an error."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    wall, cpu = [], []
    for _ in range(repeats + 1):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
        wall.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(wall[1:]), statistics.median(cpu[1:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = parser.parse_args()
    ltlx = ltlx_argv()
    cases = {"python -c pass": [sys.executable, "-c", "pass"], "ltlx --help": [*ltlx, "--help"]}
    cases |= {f"ltlx {c} --help": [*ltlx, c, "--help"] for c in COMMANDS}
    cases["ltlx compile 'F a' --format json"] = [*ltlx, "compile", "F a", "--format", "json"]
    results = {name: process_median(argv, args.repeats) for name, argv in cases.items()}
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, median of {args.repeats}")
    print(f"{'command':<36} {'wall s':>7} {'CPU s':>7}")
    for name, (wall, cpu) in results.items():
        print(f"{name:<36} {wall:7.3f} {cpu:7.3f}")
    if args.json:
        figures = {name: {"wall_s": wall, "cpu_s": cpu} for name, (wall, cpu) in results.items()}
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
