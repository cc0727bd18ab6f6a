"""A newcomer's first hour, checked: build the wheel, install it into a fresh venv, and run the
README's commands from an empty temporary directory (no checkout in sight).

    python3 benchmarks/newcomer.py                 # prints one line per check, exits 1 on a failure
    python3 benchmarks/newcomer.py --keep DIR      # keep the venv and the working directory in DIR

Nothing is downloaded: the wheel is built with `--no-build-isolation` and installed with
`--no-deps`; the fresh venv sees the dependencies of the interpreter running this script through a
`.pth` line naming its site-packages (so ltlx itself comes from the wheel, not from the checkout).
Checks: exit codes; no `…` (a cut cell) in piped output; `--format json` parses; `run.json` has
the version and `git: null`; a non-terminal `ltlx eval` and `ltlx train` print a plain progress
line at least every 30 s and no terminal control characters; `ltlx … | head -1` exits 0 quietly.
"""

from __future__ import annotations

import argparse
import json
import os
import site
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_PROGRESS_GAP_S = 30.0


def install_wheel(base: Path) -> Path:
    """Build ltlx's wheel, install it into a fresh venv under `base`; return the venv's bin/."""
    wheels = base / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(wheels), str(ROOT)], check=True)
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], check=True, capture_output=True, text=True).stdout.strip()
    Path(purelib, "newcomer_deps.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    wheel = next(wheels.glob("ltlx-*.whl"))
    env = {**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1", "PIP_ROOT_USER_ACTION": "ignore"}
    subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True, env=env)
    return venv / "bin"


class Checks:
    def __init__(self, bin_dir: Path, cwd: Path) -> None:
        self.bin, self.cwd, self.failures = bin_dir, cwd, 0
        self.env = {k: v for k, v in os.environ.items() if k not in ("LTLX_EXPERIMENTS", "LTLX_RESULTS", "COLUMNS", "PYTHONPATH")}
        self.env.update(PYTHONHASHSEED="0", MPLBACKEND="Agg")

    def check(self, name: str, ok: bool, detail: str = "") -> None:
        self.failures += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail and not ok else ""), flush=True)

    def ltlx(self, *args: str, expect: int = 0) -> subprocess.CompletedProcess[str]:
        out = subprocess.run([str(self.bin / "ltlx"), *args], cwd=self.cwd, env=self.env, capture_output=True, text=True, timeout=900)
        self.check(f"ltlx {' '.join(args)} exits {expect}", out.returncode == expect, out.stderr[-800:])
        self.check(f"ltlx {' '.join(args)}: nothing cut in the pipe", "…" not in out.stdout, out.stdout[:400])
        return out

    def json_of(self, name: str, text: str) -> dict:
        try:
            data = json.loads(text)
        except ValueError as err:
            self.check(f"{name} is JSON", False, str(err))
            return {}
        self.check(f"{name} is JSON", isinstance(data, dict))
        return data

    def closed_pipe(self, *args: str) -> None:
        """`ltlx ARGS | head -1`: the reader leaves after one line; ltlx must end quietly with 0."""
        shell = f"{self.bin / 'ltlx'} {' '.join(args)} | head -1; exit ${{PIPESTATUS[0]}}"
        out = subprocess.run(["bash", "-c", shell], cwd=self.cwd, env=self.env, capture_output=True, text=True)
        self.check(f"ltlx {' '.join(args)} | head -1 exits 0 quietly", out.returncode == 0 and not out.stderr.strip(), out.stderr[-400:])

    def progress_gaps(self, *args: str, marker: str = " episodes/s ") -> None:
        """Run `ltlx ARGS` with stderr a pipe, timing each progress line (holding `marker`) as it arrives."""
        proc = subprocess.Popen([str(self.bin / "ltlx"), *args], cwd=self.cwd, env=self.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert proc.stderr is not None
        start, stamps, lines = time.monotonic(), [], []
        for line in proc.stderr:
            stamps.append(time.monotonic())
            lines.append(line)
        proc.wait()
        progress = [t for t, line in zip(stamps, lines, strict=True) if marker in line]
        marks = [start, *progress, time.monotonic()]
        gap = max(b - a for a, b in zip(marks, marks[1:], strict=False))
        self.check(f"ltlx {' '.join(args)} exits 0", proc.returncode == 0, "".join(lines[-5:]))
        self.check(f"progress lines in a non-terminal {args[0]}", len(progress) >= 2, "".join(lines[:5]))
        self.check(f"a progress line at least every {MAX_PROGRESS_GAP_S:.0f} s (longest gap {gap:.1f} s)", gap <= MAX_PROGRESS_GAP_S)
        self.check("no terminal control characters in the log", not any("\x1b" in line or "\r" in line for line in lines))


def run_checks(bin_dir: Path, cwd: Path) -> int:
    c = Checks(bin_dir, cwd)
    version = subprocess.run([str(bin_dir / "python"), "-c", "import ltlx, importlib.metadata as m; print(ltlx.__file__); print(m.version('ltlx'))"],
                             cwd=cwd, env=c.env, capture_output=True, text=True, check=True).stdout.split()  # fmt: skip
    c.check("ltlx is imported from the installed wheel", str(bin_dir.parent) in version[0], version[0])
    listing = c.ltlx("experiments")
    c.check("the listing names built-in entries in full", any("zones-ltl2action" in line and "built-in" in line for line in listing.stdout.splitlines()))
    c.json_of("ltlx experiments --format json", c.ltlx("experiments", "--format", "json").stdout)
    c.ltlx("eval", "--help")
    trained = c.ltlx("train", "toy", "--steps", "2000")
    run = Path(trained.stdout.strip().splitlines()[-1]) if trained.stdout.strip() else cwd
    info = json.loads((cwd / run / "run.json").read_text()) if (cwd / run / "run.json").is_file() else {}
    c.check("run.json records the version and git: null", info.get("version") == version[1] and info.get("git", "absent") is None, str(info)[:300])
    c.ltlx("eval", "--tasks", "toy", "--method", "random", "--episodes", "1")
    summary = c.json_of("ltlx eval --format json", c.ltlx("eval", "--tasks", "toy", "--run", str(run), "--episodes", "1", "--format", "json").stdout)
    c.check("the eval JSON holds the overall summary", bool(summary.get("evaluations")) and "success_rate" in summary["evaluations"][0]["overall"])
    plotted = c.ltlx("plot", str(run))
    c.check("the plot exists", (cwd / plotted.stdout.strip().splitlines()[-1]).is_file() if plotted.stdout.strip() else False)
    c.ltlx("compile", "!c U (a & (!c U b))", "--out", "tg.png")
    c.check("the task-graph drawing exists", (cwd / "tg.png").is_file())
    c.json_of("ltlx inspect --format json", c.ltlx("inspect", "!c U (a & (!c U b))", "--run", str(run), "--format", "json").stdout)
    c.ltlx("experiments", "nope", expect=2)
    c.progress_gaps("eval", "--tasks", "toy", "--method", "random", "--episodes", "150", "--out", "progress.csv")
    c.progress_gaps("train", "toy", "--steps", "8000", marker=" steps/s ")
    c.closed_pipe("experiments")
    c.closed_pipe("compile", "'!c U (a & (!c U b))'")
    print(f"{c.failures} failure(s)")
    return 1 if c.failures else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", type=Path, default=None, help="build and run in DIR and keep it")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="ltlx-newcomer-") as tmp:
        base = args.keep or Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()
        bin_dir = install_wheel(base)
        print(f"installed the wheel into {bin_dir.parent} in {time.monotonic() - t0:.1f} s", flush=True)
        work = base / "work"
        work.mkdir(exist_ok=True)
        code = run_checks(bin_dir, work)
        print(f"total {time.monotonic() - t0:.1f} s")
        return code


if __name__ == "__main__":
    sys.exit(main())
