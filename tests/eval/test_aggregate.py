"""Curves, summaries and comparison tables from hand-made episode rows."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from ltlx.eval.aggregate import compare_table, default_budgets, learning_curve, per_run, significance_table, summary_table
from ltlx.eval.results_csv import COLUMNS


def _episodes(method: str, run: str, seed: int, step: int, outcomes: str, task: str = "t0") -> list[dict]:
    """outcomes: one char per episode: s = success (5 steps), v = violation (3 steps), f = failure."""
    rows = []
    for e, o in enumerate(outcomes):
        steps = {"s": 5, "v": 3, "f": 10}[o]
        ret = {"s": 0.9**4, "v": -(0.9**2), "f": 0.0}[o]
        rows.append(dict(zip(COLUMNS, (run, method, seed, step, "toy", task, e, e, o == "s", o == "v", steps, ret), strict=True)))
    return rows


def _frame(*parts: list[dict]) -> pd.DataFrame:
    return pd.DataFrame([r for p in parts for r in p])


def test_learning_curve_averages_runs_then_methods() -> None:
    df = _frame(
        _episodes("ltlx", "r0", 0, 100, "ssff"), _episodes("ltlx", "r1", 1, 100, "ssss"),
        _episodes("ltlx", "r0", 0, 200, "ssss"), _episodes("ltlx", "r1", 1, 200, "ssss"),
        _episodes("random", "rnd", 0, 0, "svff"),
    )  # fmt: skip
    curve = learning_curve(df, "success_rate")
    ltlx = curve[curve["method"] == "ltlx"]
    assert ltlx["env_step"].tolist() == [100, 200]
    assert ltlx["mean"].tolist() == pytest.approx([0.75, 1.0]) and ltlx["runs"].tolist() == [2, 2]
    first = ltlx.iloc[0]
    assert 0.5 <= first["low"] <= 0.75 <= first["high"] <= 1.0
    assert ltlx.iloc[1]["low"] == ltlx.iloc[1]["high"] == 1.0
    rnd = curve[curve["method"] == "random"].iloc[0]  # one run: the band bootstraps its episodes
    assert rnd["mean"] == 0.25 and rnd["runs"] == 1 and rnd["low"] < 0.25 < rnd["high"]
    returns = learning_curve(df, "discounted_return")
    assert returns[returns["method"] == "random"]["mean"].iloc[0] == pytest.approx((0.9**4 - 0.9**2) / 4)
    with pytest.raises(ValueError, match="unknown metric"):
        learning_curve(df, "reward")


def test_summary_table_per_task_and_overall() -> None:
    df = _frame(_episodes("ltlx", "r0", 0, 5, "ssvf", task="t0"), _episodes("ltlx", "r0", 0, 5, "ffff", task="t1"))
    table = summary_table(df).set_index("task")
    assert table.index.tolist() == ["t0", "t1", "overall"]
    assert table.loc["t0", "success_rate"] == 0.5 and table.loc["t0", "violation_rate"] == 0.25
    assert table.loc["t0", "mean_steps_success"] == 5.0 and math.isnan(table.loc["t1", "mean_steps_success"])
    assert table.loc["overall", "episodes"] == 8 and table.loc["overall", "success_rate"] == 0.25
    overall = table.loc["overall"]
    assert overall["success_low"] < 0.25 < overall["success_high"]
    assert overall["discounted_return"] == pytest.approx((2 * 0.9**4 - 0.9**2) / 8)
    assert overall["return_low"] < overall["discounted_return"] < overall["return_high"]


def test_compare_at_matched_budgets_and_steps_to_threshold() -> None:
    df = _frame(
        _episodes("ltlx", "a0", 0, 100, "ffff"), _episodes("ltlx", "a0", 0, 200, "sssf"), _episodes("ltlx", "a0", 0, 300, "ssss"),
        _episodes("ltlx", "a1", 1, 100, "sfff"), _episodes("ltlx", "a1", 1, 200, "ssss"), _episodes("ltlx", "a1", 1, 300, "ssss"),
        _episodes("base", "b0", 0, 150, "ffff"), _episodes("base", "b0", 0, 250, "ssff"),
        _episodes("oracle", "oracle", 0, 0, "ssss"),
    )  # fmt: skip
    assert default_budgets(df) == [250]
    table = compare_table(df, threshold=0.8).set_index("method")
    assert table.loc["ltlx", "evaluated_at"] == "200" and table.loc["ltlx", "success_rate"] == pytest.approx(0.875)
    assert table.loc["ltlx", "runs"] == 2 and table.loc["ltlx", "steps_to_threshold"] == 200
    assert table.loc["base", "evaluated_at"] == "250" and table.loc["base", "success_rate"] == 0.5
    assert math.isnan(table.loc["base", "steps_to_threshold"])
    assert table.loc["oracle", "success_rate"] == 1.0 and table.loc["oracle", "steps_to_threshold"] == 0
    early = compare_table(df, [120]).set_index("method")
    assert early.loc["ltlx", "success_rate"] == pytest.approx(0.125) and "base" not in early.index
    assert per_run(df).groupby("method")["run"].nunique().to_dict() == {"base": 1, "ltlx": 2, "oracle": 1}


def test_compare_intervals_over_runs_stay_inside_the_metric_range() -> None:
    # two runs far apart: the Student-t interval of their mean would reach below 0 and above 1
    df = _frame(_episodes("ltlx", "a0", 0, 100, "ssss"), _episodes("ltlx", "a1", 1, 100, "vvvf"))
    row = compare_table(df).set_index("method").loc["ltlx"]
    assert row["success_rate"] == 0.5 and row["success_rate_low"] == 0.0 and row["success_rate_high"] == 1.0
    assert row["violation_rate"] == 0.375 and row["violation_rate_low"] == 0.0 and row["violation_rate_high"] == 1.0
    assert -1.0 <= row["discounted_return_low"] < row["discounted_return"] < row["discounted_return_high"] <= 1.0


def test_significance_table_tests_each_method_against_the_reference_over_seeds() -> None:
    rows = []
    rates = {"ltlx": [1.0, 0.9, 0.95, 1.0, 0.9], "gcrl-ltl": [0.5, 0.7, 0.6, 0.4, 0.6], "one-seed": [0.8]}
    for method, per_seed in rates.items():
        for seed, rate in enumerate(per_seed):
            for episode in range(20):
                success = episode < round(rate * 20)
                rows.append({"method": method, "run": f"{method}-{seed}", "seed": seed, "env_step": 1000, "task": "t",
                             "episode": episode, "success": success, "violation": False,
                             "discounted_return": 0.5 if success else 0.0})  # fmt: skip
    table = significance_table(pd.DataFrame(rows), "ltlx").set_index("method")
    gcrl = table.loc["gcrl-ltl"]
    assert gcrl["runs"] == 5 and gcrl["reference_runs"] == 5 and gcrl["budget"] == 1000
    assert gcrl["difference"] == pytest.approx(0.56 - 0.95) and gcrl["p_value"] < 0.001 and gcrl["hedges_g"] < -3
    assert math.isnan(table.loc["one-seed", "p_value"]) and table.loc["one-seed", "difference"] == pytest.approx(0.8 - 0.95)
    assert "ltlx" not in table.index
    with pytest.raises(ValueError, match="reference method"):
        significance_table(pd.DataFrame(rows), "nope")
