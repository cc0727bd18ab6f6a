"""The CLI imports its engines inside the commands: `--help` loads no heavy library, `compile` only Spot.

Each case runs `ltlx.cli.app.main` in a fresh interpreter (this test process has long imported
everything) and reads which of the heavy libraries ended up in `sys.modules`.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("torch", "spot", "gymnasium", "mujoco", "minigrid", "pandas", "matplotlib", "numpy", "networkx")

PROBE = f"""
import json, sys
from ltlx.cli.app import main
code = main(sys.argv[1:])
heavy = sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r}))
print(json.dumps({{"code": code, "heavy": heavy}}), file=sys.stderr)
"""


def _heavy_after(*args: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True, check=True)
    report = json.loads(done.stderr.strip().splitlines()[-1])
    assert report["code"] == 0, done.stderr
    return report["heavy"]


@pytest.mark.parametrize("command", ["", "compile", "train", "eval", "experiments", "inspect", "plot"])
def test_help_imports_no_heavy_library(command: str) -> None:
    assert _heavy_after(*command.split(), "--help") == []


def test_batch_compile_to_jsonl_imports_spot_only(tmp_path) -> None:
    formulas = tmp_path / "formulas.txt"
    formulas.write_text("F a\n!a U b\nF (a & F b)\n")
    assert _heavy_after("compile", "-f", str(formulas), "--format", "jsonl") == ["spot"]
