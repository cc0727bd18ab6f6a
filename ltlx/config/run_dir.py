"""Run folders: `<results>/runs/<experiment>/<env>__<method>__seed<k>__<UTC time>/`.

Each run folder records what is needed to reproduce and audit it: the resolved configuration
(`config.resolved.yaml`), and `run.json` with the command line, ltlx's version and the other package
versions, the git commit (and whether the tree was dirty; null outside a git checkout) and the
start time; each `--resume` that trains to its end appends the same of its own to `resumes`, and a
fork (`ltlx train --fork`: a copy continued from the source's checkpoint under changed settings)
records its source, step and overrides in `forked_from`. Training writes its metrics CSVs and checkpoints into the same folder; `newest_run` is how `ltlx eval` finds a run when none is named.
"""

from __future__ import annotations

import datetime as dt
import json
import platform
import shutil
import subprocess
import sys
from collections.abc import Iterable, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from ltlx.config.registry import apply_overrides
from ltlx.config.schema import ExperimentConfig
from ltlx.config.strict import ConfigError, from_mapping, to_plain
from ltlx.files import is_temporary, write_text_atomic

CONFIG_NAME = "config.resolved.yaml"
RUN_INFO_NAME = "run.json"
_PACKAGES = ("ltlx", "torch", "numpy", "gymnasium", "minigrid", "mujoco", "spottl", "networkx", "pandas")


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_commit(cwd: Path | None = None) -> dict[str, Any] | None:
    """The checkout's HEAD and whether tracked files differ from it; None when ltlx does not run
    from a git checkout (an installed wheel), where `version` in run.json identifies the code."""
    where = (cwd or Path(__file__).resolve().parents[2]).resolve()
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=where, capture_output=True, text=True, check=True).stdout.strip()
        if Path(top).resolve() != where:  # site-packages inside some unrelated repository
            return None
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=where, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return {"commit": head, "dirty": bool(dirty)}


def runs_root(results: Path) -> Path:
    return results / "runs"


def create_run_dir(results: Path, config: ExperimentConfig, argv: list[str] | None = None, now: dt.datetime | None = None) -> Path:
    """Make a new run folder and write the resolved config and run information into it."""
    stamp = (now or dt.datetime.now(dt.UTC)).strftime("%Y%m%dT%H%M%SZ")
    base = runs_root(results) / config.name
    name = f"{config.env.name}__{config.method}__seed{config.seed}__{stamp}"
    path, k = base / name, 1
    while path.exists():  # two runs started in the same second
        k += 1
        path = base / f"{name}-{k}"
    path.mkdir(parents=True)
    write_text_atomic(path / CONFIG_NAME, yaml.safe_dump(to_plain(config), sort_keys=False))
    info = {
        "experiment": config.name,
        "argv": list(sys.argv if argv is None else argv),
        "started": stamp,
        "version": package_versions()["ltlx"],
        "versions": package_versions(),
        "git": git_commit(),
        "host": platform.node(),
    }
    write_text_atomic(path / RUN_INFO_NAME, json.dumps(info, indent=2) + "\n")
    return path


def record_resume(run: Path, from_step: int, total_steps: int, argv: list[str] | None = None, now: dt.datetime | None = None) -> None:
    """Append a finished resume to run.json's `resumes`: when it ended, from which step to how
    many, the command line and the git commit. A run continued under newer code says so; the
    folder's `git` entry stays the commit it was started with."""
    path = run / RUN_INFO_NAME
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return  # a missing or damaged run.json is left as it is, never replaced by a stub
    if not isinstance(info, dict):
        return
    info.setdefault("resumes", []).append({
        "at": (now or dt.datetime.now(dt.UTC)).strftime("%Y%m%dT%H%M%SZ"),
        "from_step": int(from_step),
        "total_steps": int(total_steps),
        "argv": list(sys.argv if argv is None else argv),
        "version": package_versions()["ltlx"],
        "git": git_commit(),
    })  # fmt: skip
    write_text_atomic(path, json.dumps(info, indent=2) + "\n")


def load_run_config(run: Path, overrides: Iterable[str] = ()) -> ExperimentConfig:
    """The resolved config a run was started with, with `--set`-style `overrides` applied
    (strictly re-validated)."""
    path = run / CONFIG_NAME
    if not path.is_file():
        raise ConfigError(f"{run} is not a run folder (no {CONFIG_NAME})")
    data = yaml.safe_load(path.read_text())
    return from_mapping(ExperimentConfig, apply_overrides(data, overrides), str(path))


def fork_run_dir(source: Path, results: Path, config: ExperimentConfig, *, first: Sequence[str] = (), skip: Sequence[str] = (),
                 argv: list[str] | None = None, now: dt.datetime | None = None) -> Path:  # fmt: skip
    """A new run folder for `config` (the source's config with a fork's overrides) holding copies
    of `source`'s files: those named in `first` before the rest, none named in `skip` (a lock the
    source holds while it trains), none that the new folder already has (its config and run.json)
    and no unfinished atomic write. Copy failures (a full disk) are OSErrors, with the new folder
    removed.
    `record_fork` then says where it came from; the engine resumes it as any run."""
    path = create_run_dir(results, config, argv=argv, now=now)
    try:
        items = sorted(source.iterdir(), key=lambda item: (item.name not in first, item.name))
        for item in items:
            if item.name in skip or is_temporary(item.name) or (path / item.name).exists():
                continue
            try:
                if item.is_dir():
                    shutil.copytree(item, path / item.name, ignore=_temporaries)
                else:
                    shutil.copy2(item, path / item.name)
            except FileNotFoundError:  # removed by the source while it trains: not part of any step
                continue
    except BaseException:
        shutil.rmtree(path, ignore_errors=True)
        raise
    return path


def _temporaries(folder: str, names: list[str]) -> set[str]:
    """`shutil.copytree`'s ignore: the unfinished atomic writes of a run still training."""
    return {name for name in names if is_temporary(name)}


def record_fork(run_dir: Path, source: Path, step: int, overrides: Sequence[str]) -> None:
    """Record in run.json's `forked_from` the run, checkpoint step and overrides a fork started from."""
    path = run_dir / RUN_INFO_NAME
    info = json.loads(path.read_text(encoding="utf-8"))
    info["forked_from"] = {"run": str(source), "step": int(step), "overrides": list(overrides)}
    write_text_atomic(path, json.dumps(info, indent=2) + "\n")


def newest_run(results: Path, experiment: str) -> Path | None:
    """The most recently started run folder of `experiment`, or None."""
    base = runs_root(results) / experiment
    runs = [p for p in base.iterdir() if (p / CONFIG_NAME).is_file()] if base.is_dir() else []
    return max(runs, key=lambda p: (p.name.split("__")[-1], p.name)) if runs else None


def logged_steps(run_dir: Path) -> int:
    """The last step logged in the run's metrics.csv (0 if none): how far a run has trained, read
    without loading its checkpoint."""
    path = run_dir / "metrics.csv"
    try:
        lines = path.read_text(encoding="utf-8").strip().splitlines()
        return int(float(lines[-1].split(",", 1)[0])) if len(lines) > 1 else 0
    except (OSError, ValueError, UnicodeDecodeError):
        return 0
