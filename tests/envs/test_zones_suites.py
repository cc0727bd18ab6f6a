"""ZoneEnv task suites in ltlx/registry/suites/zones.yaml: shape, distributions, regeneration, Spot syntax."""

from __future__ import annotations

import itertools
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from ltlx.envs.catalog import ENVS
from tests.repo_scripts import load_script

ROOT = Path(__file__).resolve().parents[2]
SUITES = ROOT / "ltlx" / "registry" / "suites" / "zones.yaml"
SCRIPT = ROOT / "scripts" / "make_zone_suites.py"
RECORDED_SEED = 20261213
PROP = r'(J|Y|"R"|"W")'
ONE_LEVEL = re.compile(rf"^!{PROP} U {PROP}$")
TWO_LEVEL = re.compile(rf"^!{PROP} U \({PROP} & \(!{PROP} U {PROP}\)\)$")
CHAIN = re.compile(rf"^F\({PROP} & F\({PROP} & F\({PROP} & F {PROP}\)\)\)$")


def _generator():
    return load_script("scripts/make_zone_suites.py")


@pytest.fixture(scope="module")
def suites():
    return yaml.safe_load(SUITES.read_text())["suites"]


def _props(match: re.Match) -> list[str]:
    return [g.strip('"') for g in match.groups()]


def test_stored_file_is_what_the_recorded_seed_generates(suites):
    gen = _generator()
    assert SUITES.read_text() == gen.render_yaml(RECORDED_SEED)
    assert all(s["generator"] == f"python3 scripts/make_zone_suites.py --seed {RECORDED_SEED}" for s in suites.values())
    assert gen.ZONE_PROPS == ENVS["zones"].propositions
    assert gen.render_yaml(RECORDED_SEED + 1) != gen.render_yaml(RECORDED_SEED)


def test_avoidance_is_until_1_2_1_1(suites):
    suite = suites["avoidance"]
    assert suite["env"] == "zones" and suite["gamma"] == 0.998 and len(suite["tasks"]) == 50
    kinds = []
    for task in suite["tasks"]:
        m = ONE_LEVEL.match(task["formula"]) or TWO_LEVEL.match(task["formula"])
        assert m, task["formula"]
        props = _props(m)
        assert len(set(props)) == len(props), f"repeated proposition in {task['formula']}"
        kinds.append(len(props))
    assert set(kinds) == {2, 4}  # both templates occur (each with probability 1/2)
    assert 15 <= kinds.count(2) <= 35
    assert len({t["layout_seed"] for t in suite["tasks"]}) == 50


def test_chain_covers_every_permutation_once(suites):
    suite = suites["chain"]
    orders = [tuple(_props(CHAIN.match(t["formula"]))) for t in suite["tasks"]]
    assert sorted(orders) == sorted(itertools.permutations(("J", "R", "W", "Y")))


def test_deepltl_finite_has_the_six_test_formulas(suites):
    suite = suites["deepltl-finite"]
    assert suite["env"] == "zones-deepltl" and len(suite["tasks"]) == 6
    words = set(re.findall(r"[a-z]+", " ".join(t["formula"] for t in suite["tasks"])))
    assert words == set(ENVS["zones-deepltl"].propositions)


def test_generalization_uses_no_training_template_shape(suites):
    gen = _generator()
    suite = suites["generalization"]
    assert suite["env"] == "zones" and suite["gamma"] == 0.998 and len(suite["tasks"]) == 50
    shapes = dict(gen.GENERALIZATION_SHAPES)
    seen = set()
    for task in suite["tasks"]:
        shape = task["name"].split("-", 2)[2]
        pattern = re.escape(shapes[shape]).replace(r"\{", "{").replace(r"\}", "}")
        m = re.fullmatch(pattern.format(a=PROP, b=PROP, c=PROP, d=PROP), task["formula"])
        assert m, (shape, task["formula"])
        # Each placeholder is a different proposition ({d} of seq3-avoid recurs as one avoid set).
        assert len(set(_props(m))) == len(set(re.findall(r"{(\w)}", shapes[shape]))), task["formula"]
        seen.add(shape)
    assert seen == set(shapes)
    assert len({t["layout_seed"] for t in suite["tasks"]}) == 50


@pytest.mark.spot
def test_no_generalization_task_is_a_training_template(suites):
    spot = pytest.importorskip("spot")
    from ltlx.ltl.templates import TEMPLATES

    experiments = yaml.safe_load((ROOT / "ltlx" / "registry" / "zones.yaml").read_text())["experiments"]
    trained = {t for e in experiments.values() for t in e.get("task_graph", {}).get("templates", [])}
    assert trained
    for task in suites["generalization"]["tasks"]:
        formula = spot.formula(task["formula"])
        aps = sorted(a.ap_name() for a in spot.atomic_prop_collect(formula))
        for name in trained:
            template = TEMPLATES[name]
            if template.arity != len(aps):
                continue
            for order in itertools.permutations(aps):
                filled = spot.formula(template.fill([f'"{p}"' for p in order]))
                assert not spot.are_equivalent(formula, filled), (task["formula"], name, order)


def test_loads_through_the_experiment_registry(tmp_path):
    registry = pytest.importorskip("ltlx.config.registry")
    shutil.copy(SUITES, tmp_path / "zones.yaml")
    loaded = registry.load_registry(tmp_path)
    assert sorted(loaded.suites) == ["avoidance", "chain", "deepltl-finite", "generalization"]
    assert loaded.suite("avoidance").tasks[0].layout_seed == yaml.safe_load(SUITES.read_text())["suites"]["avoidance"]["tasks"][0]["layout_seed"]


def test_generator_cli_writes_the_file_atomically(tmp_path):
    out = tmp_path / "suites" / "zones.yaml"
    subprocess.run([sys.executable, str(SCRIPT), "--seed", str(RECORDED_SEED), "--out", str(out)], check=True, capture_output=True)
    assert out.read_text() == SUITES.read_text()
    assert [p.name for p in out.parent.iterdir()] == ["zones.yaml"]  # no temporary file left behind


@pytest.mark.spot
def test_every_formula_parses_in_spot_over_the_env_propositions(suites):
    spot = pytest.importorskip("spot")
    for suite in suites.values():
        props = set(ENVS[suite["env"]].propositions)
        for task in suite["tasks"]:
            formula = spot.formula(task["formula"])
            aps = {a.ap_name() for a in spot.atomic_prop_collect(formula)}
            assert aps <= props, (task["formula"], aps)
            assert spot.mp_class(formula) == "G", f"{task['formula']} is not co-safe (guarantee class)"
