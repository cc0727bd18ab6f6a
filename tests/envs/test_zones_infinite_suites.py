"""The infinite-horizon ZoneEnv suites: regenerated exactly, DeepLTL's formulas verbatim, every task
an infinite-horizon one with a reachable accepting cycle."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.compile import compile_formula

ROOT = Path(__file__).resolve().parents[2]
SUITES = ROOT / "ltlx" / "registry" / "suites" / "zones_infinite.yaml"
SCRIPT = ROOT / "scripts" / "make_infinite_suites.py"
RECORDED_SEED = 20261216


def test_generator_reproduces_the_committed_file(tmp_path: Path) -> None:
    out = tmp_path / "zones_infinite.yaml"
    subprocess.run([sys.executable, str(SCRIPT), "--seed", str(RECORDED_SEED), "--out", str(out)], check=True, capture_output=True)
    assert out.read_text() == SUITES.read_text()


def test_suite_shapes() -> None:
    suites = yaml.safe_load(SUITES.read_text())["suites"]
    assert sorted(suites) == ["deepltl-infinite", "infinite"]
    infinite, deepltl = suites["infinite"], suites["deepltl-infinite"]
    assert infinite["env"] == "zones" and deepltl["env"] == "zones-deepltl"
    families = [t["name"].split("-", 2)[2] for t in infinite["tasks"]]
    assert sorted(set(families)) == sorted(["patrol2", "patrol3", "patrol2-avoid", "patrol3-avoid", "stay", "stay-avoid", "stay-after", "traverse"])
    assert all(families.count(f) == 2 for f in set(families))
    assert len({t["formula"] for t in infinite["tasks"]}) == len(infinite["tasks"])  # the two instances differ
    assert [t["formula"] for t in deepltl["tasks"]] == [
        "GF blue & GF green", "GF blue & GF green & GF yellow & G !magenta", "FG blue", "FG blue & F(yellow & F green)",
        "FG magenta & G !yellow", "G((green | yellow) -> F blue) & FG(green | magenta)",
    ]  # fmt: skip


@pytest.mark.spot
def test_every_task_is_infinite_horizon_with_a_reachable_accepting_cycle() -> None:
    for suite in yaml.safe_load(SUITES.read_text())["suites"].values():
        env = ENVS[suite["env"]]
        for task in suite["tasks"]:
            c = compile_formula(task["formula"], propositions=env.propositions, aliases=dict(env.aliases), infinite=True)
            kind = "ldba" if "FG" in task["formula"] else "buchi"
            assert c.task_graph.acceptance == kind and c.task_graph.goal_reachable(), task
            if "G !" in task["formula"]:
                assert c.task_graph.rejecting, task  # the avoid part has a rejecting sink
