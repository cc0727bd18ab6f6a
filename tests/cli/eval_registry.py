"""A private experiment registry for the eval/plot CLI tests: the checkout's suites and published
numbers plus one toy experiment, used as the user registry (it adds to the built-in entries)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parents[2] / "ltlx" / "registry"

TOY_EXPERIMENT = """experiments:
  toy-eval:
    description: "toy experiment for eval CLI tests"
    method: ltlx
    env: {name: toy}
    total_steps: 1000
    eval_suite: toy
"""


def private_registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    root = tmp_path / "experiments"
    shutil.copytree(EXPERIMENTS / "suites", root / "suites")
    shutil.copytree(EXPERIMENTS / "published", root / "published")
    (root / "toy_eval.yaml").write_text(TOY_EXPERIMENT)
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(root))
    monkeypatch.chdir(tmp_path)
    return root
