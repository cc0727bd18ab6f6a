"""The ZoneEnv oracle on infinite-horizon tasks: patrols go round, stays hover, G !p holds."""

from __future__ import annotations

import pytest

from ltlx.config.schema import SuiteTask, TaskSuite
from ltlx.envs.zones.params import variant_params
from ltlx.eval.evaluate import evaluate_suite
from ltlx.eval.zones_oracle import ZoneOracle

pytestmark = pytest.mark.spot


def _suite(env: str, formulas: tuple[str, ...]) -> TaskSuite:
    tasks = tuple(SuiteTask(name=f"t{k}", formula=f, layout_seed=700 + k) for k, f in enumerate(formulas))
    return TaskSuite(name="inf", description="", env=env, gamma=0.998, tasks=tasks)


def test_oracle_patrols_and_stays_without_violations_on_zoneenv() -> None:
    formulas = ('GF J & GF "W" & G !Y', 'FG "R" & G !J')
    rows = evaluate_suite(ZoneOracle(variant_params("ltl2action")), _suite("zones", formulas), episodes=2, seed=0, num_envs=2, max_steps=600)
    patrol, stay = rows
    assert all(r.steps == 600 and r.rejecting_sink is False and not r.violation for r in rows)
    assert patrol.accepting_visits >= 2  # round trips J → W → J ... within 600 steps
    assert stay.accepting_visits >= 300  # reached R, then hovered inside it


def test_oracle_on_deepltl_variant_stay_after_a_sequence() -> None:
    rows = evaluate_suite(
        ZoneOracle(variant_params("deepltl")), _suite("zones-deepltl", ("FG blue & F(yellow & F green)",)), episodes=1, seed=0, num_envs=1, max_steps=700
    )
    assert rows[0].accepting_visits >= 100 and not rows[0].violation
