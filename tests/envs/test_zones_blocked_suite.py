"""The `blocked` ZoneEnv suite: regenerated exactly, and on every task's layout the straight line
to the target zone crosses a forbidden zone that the oracle steers round."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from ltlx.config.registry import load_registry
from ltlx.envs.vector import make_vector_env
from tests.repo_scripts import load_script

ROOT = Path(__file__).resolve().parents[2]
SUITES = ROOT / "ltlx" / "registry" / "suites" / "zones_blocked.yaml"
SCRIPT = ROOT / "scripts" / "make_blocked_suite.py"
RECORDED_SEED = 20261224
PROP = r'(J|Y|"R"|"W")'


def _tasks() -> list[dict]:
    return yaml.safe_load(SUITES.read_text())["suites"]["blocked"]["tasks"]


@pytest.mark.slow  # about 13 s of env resets; the layout test below checks every task's layout quickly
def test_generator_reproduces_the_committed_file(tmp_path: Path) -> None:
    out = tmp_path / "zones_blocked.yaml"
    subprocess.run([sys.executable, str(SCRIPT), "--seed", str(RECORDED_SEED), "--out", str(out)], check=True, capture_output=True)
    assert out.read_text() == SUITES.read_text()


def test_every_layout_puts_a_forbidden_zone_on_the_line_to_the_target() -> None:
    gen = load_script("scripts/make_blocked_suite.py")
    tasks = _tasks()
    assert len(tasks) == gen.SIZE == 100 and len({t["layout_seed"] for t in tasks}) == len(tasks)
    env = make_vector_env("zones", 1)
    try:
        for task in tasks:
            forbidden, target = (p.strip('"') for p in re.fullmatch(rf"!{PROP} U {PROP}", task["formula"]).groups())
            env.reset(seed=[task["layout_seed"]])
            layout = env.layout(0)
            robot = np.asarray(layout["robot_pos"], dtype=float)
            assert gen.blocking(robot, layout["zones"], forbidden, target), task
            near = min(np.linalg.norm(np.asarray(c) - robot) for c in layout["zones"][target])
            assert near >= gen.MIN_LENGTH
    finally:
        env.close()


def test_the_rule_sees_a_zone_on_the_line_and_not_one_beside_it() -> None:
    gen = load_script("scripts/make_blocked_suite.py")
    zones = {"J": [[1.0, 0.1], [-2.0, -2.0]], "R": [[2.0, 0.0], [-2.5, 2.5]]}
    assert gen.blocking(np.zeros(2), zones, "J", "R")
    assert not gen.blocking(np.zeros(2), {**zones, "J": [[1.0, 0.5], [-2.0, -2.0]]}, "J", "R")  # 0.5 m off the line
    assert not gen.blocking(np.zeros(2), {**zones, "J": [[1.9, 0.0], [-2.0, -2.0]]}, "J", "R")  # in front of the target
    assert not gen.blocking(np.zeros(2), {**zones, "R": [[2.0, 0.0], [-2.0, 1.0]]}, "J", "R")  # the other R is as near


def test_loads_through_the_registry_with_the_zones_env() -> None:
    suite = load_registry().suite("blocked")
    assert suite.env == "zones" and len(suite.tasks) == 100
