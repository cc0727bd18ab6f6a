"""Short seeded `ltlx train` runs of every method, recorded as golden CSVs.

The training engine must give the same rows for the same seed whatever its internal structure, so
tests/train/test_golden_runs.py reruns these commands and compares their CSVs with the files in
tests/train/golden/ (timing columns excluded: they measure the machine, not the method).

    python3 tests/train/golden_runs.py record [NAME ...]   # rewrite the golden files
    python3 tests/train/golden_runs.py check [NAME ...]    # rerun and compare

Each run stops after a few chunks, so checkpoints, chunk resets and evaluations all happen.

Float results are exact only on one kind of processor: the same seed gives the same rows on one
machine, but another CPU family's vector kernels round differently, a decision flips and the runs
part. Golden files are therefore kept per machine (tests/train/golden/MACHINE/, `machine()`:
processor model and torch build), recorded from the same commit. On a machine with no recording
the test checks what still holds there: two runs give identical rows, and the CSV files and
columns are the golden ones.
"""

from __future__ import annotations

import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN_ROOT = Path(__file__).resolve().parent / "golden"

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
        # the plausibility rule and the lidar reading the recording was made with, whatever `zones` sets
        "--set", "explorer.mastered_controllable=false", "--set", "explorer.eval_mastered_controllable=null",
        "--set", "agent.sac.distance_inputs=raw", "--set", "agent.sac.goal_inputs=flat",
    ],
}  # fmt: skip
"""Golden run name -> `ltlx train` arguments."""

IGNORED_PREFIXES = ("time/",)
"""Columns that measure wall-clock time."""


def machine() -> str:
    """This machine's processor model and torch build, as a folder name: what float results
    depend on besides the code and the seed."""
    import platform

    import torch

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.partition(":")[2]
                break
    except OSError:
        pass
    slug = re.sub(r"[^a-z0-9]+", "-", model.lower()).strip("-")
    return f"{slug}__torch-{re.sub(r'[^a-z0-9.]+', '-', torch.__version__.lower())}"


def golden_dir(name: str, machine_name: str | None = None) -> Path:
    return GOLDEN_ROOT / (machine_name or machine()) / name


def recorded_machines() -> list[str]:
    return sorted(p.name for p in GOLDEN_ROOT.iterdir() if p.is_dir())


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
        target = golden_dir(name)
        shutil.rmtree(target, ignore_errors=True)
        for rel in csv_files(run_dir):
            (target / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(run_dir / rel, target / rel)


def differences(name: str, results: Path) -> list[str]:
    """What differs between a fresh run of `name` and its golden files for this machine (empty:
    identical). Without a recording for this machine: what differs between two fresh runs, and
    any CSV file or column that differs from another machine's recording."""
    run_dir = train(name, results / "first")
    golden = golden_dir(name)
    if golden.is_dir():
        return _row_differences(name, run_dir, golden)
    problems = _row_differences(name, run_dir, train(name, results / "second"))
    elsewhere = [m for m in recorded_machines() if golden_dir(name, m).is_dir()]
    if not elsewhere:
        return [*problems, f"{name}: no machine has golden files for it (record them at a verified commit)"]
    other = golden_dir(name, elsewhere[0])
    got, want = csv_files(run_dir), csv_files(other)
    if got != want:
        problems.append(f"{name}: CSV files {got} != golden {want}")
    for rel in sorted(set(got) & set(want)):
        with (run_dir / rel).open() as a, (other / rel).open() as b:
            if a.readline() != b.readline():
                problems.append(f"{name}/{rel}: columns differ from the golden file's")
    return problems


def _row_differences(name: str, run_dir: Path, golden_dir: Path) -> list[str]:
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
        against = "golden" if golden_dir(name).is_dir() else "a second run (no golden files for this machine)"
        print(f"{name} ({machine()}): {'identical' if not problems else 'DIFFERS'} to {against}")
        for p in problems:
            print("  " + p)
        failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
