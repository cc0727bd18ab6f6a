"""Short seeded `ltlx train` runs of every method, recorded as golden CSVs.

The training engine must give the same rows for the same seed whatever its internal structure, so
tests/train/test_golden_runs.py reruns these commands and compares their CSVs with the files in
tests/train/golden/ (timing columns excluded: they measure the machine, not the method).

    python3 tests/train/golden_runs.py record [NAME ...]   # rewrite the golden files
    python3 tests/train/golden_runs.py check [NAME ...]    # rerun and compare

Each run stops after a few chunks, so checkpoints, chunk resets and evaluations all happen.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent / "golden"

RUNS: dict[str, list[str]] = {
    "toy": [
        "toy", "--seed", "3", "--steps", "4000", "--set", "checkpoint_every=2000", "--set", "eval_every=2000",
        "--set", "eval_episodes=8",
    ],
    "toy-protogoal": [
        "toy-protogoal", "--seed", "3", "--steps", "4000", "--set", "checkpoint_every=2000", "--set", "eval_every=2000",
        "--set", "eval_episodes=8",
    ],
    "toy-gcrl": [
        "toy-gcrl", "--seed", "3", "--steps", "3000", "--set", "checkpoint_every=1500", "--set", "eval_every=1500",
        "--set", "eval_episodes=8", "--set", "gcrl.eval_episodes=8",
    ],
    "toy-ltl2action": [
        "toy-ltl2action", "--seed", "3", "--steps", "5120", "--set", "checkpoint_every=2048",
        "--set", "eval_every=2560", "--set", "eval_episodes=8",
    ],
    "zones": [
        "zones", "--seed", "3", "--steps", "5000", "--set", "checkpoint_every=2500", "--set", "eval_every=2500",
        "--set", "eval_episodes=2", "--set", "env.num_envs=4", "--set", "agent.learning_starts=1000",
        "--set", "explorer.lspi.warmup=1000", "--set", "explorer.lspi.every=2000", "--set", "explorer.refresh_every=1000",
        "--set", "explorer.log_every=1000", "--set", "extra_eval_suites=[]",
    ],
}  # fmt: skip
"""Golden run name -> `ltlx train` arguments."""

IGNORED_PREFIXES = ("time/",)
"""Columns that measure wall-clock time."""


def train(name: str, results: Path) -> Path:
    """Run `ltlx train` for golden run `name` into `results`; return its run folder."""
    env = {**os.environ, "PYTHONHASHSEED": "0", "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-m", "ltlx.cli.app", "train", *RUNS[name], "--results", str(results), "--quiet"]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    if out.returncode != 0:
        raise RuntimeError(f"ltlx train {name} failed ({out.returncode}):\n{out.stderr[-4000:]}")
    return Path(out.stdout.strip().splitlines()[-1])


def csv_files(run_dir: Path) -> list[Path]:
    """The run's CSV logs, relative to the run folder, sorted."""
    return sorted(p.relative_to(run_dir) for p in run_dir.rglob("*.csv"))


def comparable_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV log without its timing columns (and without the run folder's own name)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in row.items() if not k.startswith(IGNORED_PREFIXES) and k != "run"} for row in rows]


def record(name: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = train(name, Path(tmp))
        target = GOLDEN / name
        shutil.rmtree(target, ignore_errors=True)
        for rel in csv_files(run_dir):
            (target / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(run_dir / rel, target / rel)


def differences(name: str, results: Path) -> list[str]:
    """What differs between a fresh run of `name` and its golden files (empty: identical)."""
    run_dir = train(name, results)
    golden_dir = GOLDEN / name
    problems: list[str] = []
    got, want = csv_files(run_dir), csv_files(golden_dir)
    if got != want:
        problems.append(f"{name}: CSV files {got} != golden {want}")
    for rel in sorted(set(got) & set(want)):
        a, b = comparable_rows(run_dir / rel), comparable_rows(golden_dir / rel)
        if len(a) != len(b):
            problems.append(f"{name}/{rel}: {len(a)} rows, golden has {len(b)}")
            continue
        for k, (ra, rb) in enumerate(zip(a, b, strict=True)):
            if ra != rb:
                diff = {c: (ra.get(c), rb.get(c)) for c in sorted(set(ra) | set(rb)) if ra.get(c) != rb.get(c)}
                problems.append(f"{name}/{rel} row {k}: (new, golden) {diff}")
                break
    return problems


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in ("record", "check"):
        print(__doc__)
        return 2
    names = argv[1:] or list(RUNS)
    if argv[0] == "record":
        for name in names:
            record(name)
            print(f"recorded {name}")
        return 0
    failed = 0
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            problems = differences(name, Path(tmp))
        print(f"{name}: {'identical' if not problems else 'DIFFERS'}")
        for p in problems:
            print("  " + p)
        failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
