"""Whole-process start-up of the `ltlx` CLI: `--help`, each subcommand's `--help`, one compile.

Every figure is the median wall time of --repeats fresh processes (interpreter start, imports,
work, exit), as a user at a shell sees it; `python -c pass` is the floor. As for an installed
package, modules load from cached bytecode: one untimed run first writes it, with
PYTHONDONTWRITEBYTECODE (set on the dev machines) removed. Targets: `ltlx --help` <= 0.5 s. The batch-compile comparison against a bare Spot script is `benchmarks/compile.py --process`.

    python benchmarks/startup.py [--repeats 7] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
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


def process_median(argv: list[str], repeats: int) -> float:
    """Median wall seconds of `repeats` runs of `argv` after one untimed run; output discarded, a failed run is an error."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    samples = []
    for _ in range(repeats + 1):
        start = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples[1:])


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
    for name, seconds in results.items():
        print(f"{name:<36} {seconds:7.3f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
