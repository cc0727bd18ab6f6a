"""Grid expansion: seed lists, `--set` grids, trial ids, and the errors for bad input."""

from __future__ import annotations

import re

import pytest

from ltlx.sweep.grid import Axis, GridError, SweepGrid, expand, parse_axes, parse_axis, parse_seeds, split_values, trial_id


@pytest.mark.parametrize(
    ("text", "seeds"),
    [("0", (0,)), ("0-4", (0, 1, 2, 3, 4)), ("0,2,5", (0, 2, 5)), ("0-2,7", (0, 1, 2, 7)), (" 3 , 1 ", (3, 1)), ("5-5", (5,))],
)
def test_seed_lists_and_ranges(text: str, seeds: tuple[int, ...]) -> None:
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty item"),
        ("0,,1", "empty item"),
        ("4-0", "runs backwards; write 0-4"),
        ("a", "is not a seed or a range"),
        ("-1", "is not a seed or a range"),
        ("1-2-3", "is not a seed or a range"),
        ("1.5", "is not a seed or a range"),
        ("0-3,2", "seed 2 is listed twice"),
        ("4294967296", "below 2**32"),
        ("0-20000", "more than a sweep runs"),
    ],
)
def test_bad_seed_lists_name_the_problem(text: str, message: str) -> None:
    with pytest.raises(GridError, match=re.escape(message)):
        parse_seeds(text)


@pytest.mark.parametrize(
    ("text", "values"),
    [
        ("128,256", ["128", "256"]),
        ("[64,64],[256,256]", ["[64,64]", "[256,256]"]),
        ("[sequence-1,sequence-2]", ["[sequence-1,sequence-2]"]),
        ("{a: 1, b: 2},null", ["{a: 1, b: 2}", "null"]),
        ("'a,b',\"c,d\"", ["'a,b'", '"c,d"']),
        (" 1 , 2 ", ["1", "2"]),
    ],
)
def test_values_split_at_top_level_commas_only(text: str, values: list[str]) -> None:
    assert split_values(text) == values


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("agent.batch_size", "expected KEY=VALUE"),
        ("=3", "dotted name"),
        ("agent..batch_size=3", "dotted name"),
        ("agent.batch_size=128,,256", "empty value"),
        ("agent.batch_size=", "empty value"),
        ("agent.batch_size=128,128", "'128' is listed twice"),
        ("agent.sac.hidden=[64,64", "unbalanced brackets"),
        ("agent.sac.hidden=64],[64", "unbalanced brackets"),
        ("description='x", "unbalanced quote"),
        ("seed=1,2", "use --seeds"),
        ("total_steps=100", "use --steps"),
    ],
)
def test_bad_set_items_name_the_problem(item: str, message: str) -> None:
    with pytest.raises(GridError, match=re.escape(message)):
        parse_axis(item)


def test_a_key_given_twice_is_an_error() -> None:
    with pytest.raises(GridError, match="given twice; list its values in one --set agent.batch_size=V1,V2"):
        parse_axes(["agent.batch_size=128", "agent.batch_size=256"])


def test_expansion_is_the_cartesian_product_by_seed_then_experiment_then_point() -> None:
    grid = SweepGrid(
        experiments=("zones", "zones-gcrl"), seeds=(0, 1),
        axes=parse_axes(["eval_every=100000", "agent.batch_size=128,256", "agent.lr=0.001,0.0003"]),
    )  # fmt: skip
    trials = expand(grid)
    assert len(trials) == 2 * 2 * 2 * 2
    assert [t.id for t in trials[:4]] == [
        "zones_agent.batch_size=128_agent.lr=0.001_seed0",
        "zones_agent.batch_size=128_agent.lr=0.0003_seed0",
        "zones_agent.batch_size=256_agent.lr=0.001_seed0",
        "zones_agent.batch_size=256_agent.lr=0.0003_seed0",
    ]
    assert trials[4].experiment == "zones-gcrl" and trials[8].seed == 1
    # the single-valued axis is a fixed override of every trial, not part of its name
    assert all(t.overrides[0] == "eval_every=100000" for t in trials)
    assert trials[1].overrides == ("eval_every=100000", "agent.batch_size=128", "agent.lr=0.0003")
    assert trials[1].arm == "zones agent.batch_size=128 agent.lr=0.0003"
    assert len({t.id for t in trials}) == len(trials)


def test_without_a_varying_axis_ids_are_experiment_and_seed() -> None:
    trials = expand(SweepGrid(experiments=("toy", "toy-gcrl"), seeds=(0, 2)))
    assert [t.id for t in trials] == ["toy_seed0", "toy-gcrl_seed0", "toy_seed2", "toy-gcrl_seed2"]
    assert all(t.overrides == () and t.arm == t.experiment for t in trials)


def test_ids_are_deterministic_and_filesystem_safe() -> None:
    odd = (("agent.sac.hidden", "[64, 64]"),)
    first, again = trial_id("zones", odd, 0), trial_id("zones", odd, 0)
    assert first == again and re.fullmatch(r"[A-Za-z0-9._=-]+", first)
    assert first.startswith("zones_agent.sac.hidden=64-64_seed0_") and len(first.rsplit("_", 1)[1]) == 8
    # values that differ only in rewritten characters still get different ids (the hash of the exact text)
    assert trial_id("zones", (("k", "[64, 64]"),), 0) != trial_id("zones", (("k", "[64,64]"),), 0)
    long = trial_id("zones", (("task_graph.templates", "x" * 300),), 3)
    assert len(long) <= 120 and re.fullmatch(r"zones_task_graph\.templates=x+_seed3_[0-9a-f]{8}", long)


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (SweepGrid(experiments=(), seeds=(0,)), "name at least one EXPERIMENT"),
        (SweepGrid(experiments=("toy", "toy"), seeds=(0,)), "'toy' is named twice"),
        (SweepGrid(experiments=("toy",), seeds=(0,), axes=(Axis("a", tuple(map(str, range(200)))), Axis("b", tuple(map(str, range(60)))))),
         "more than a sweep runs"),
    ],
)  # fmt: skip
def test_bad_grids_are_refused(grid: SweepGrid, message: str) -> None:
    with pytest.raises(GridError, match=re.escape(message)):
        expand(grid)


def test_identity_leaves_out_the_budget() -> None:
    a = SweepGrid(experiments=("toy",), seeds=(0, 1), axes=parse_axes(["agent.batch_size=64,128"]), steps=1000)
    b = SweepGrid(experiments=("toy",), seeds=(0, 1), axes=parse_axes(["agent.batch_size=64,128"]), steps=5000)
    assert a.identity() == b.identity() == {
        "experiments": ["toy"], "seeds": [0, 1], "set": {"agent.batch_size": ["64", "128"]}, "preset": None, "device": None,
    }  # fmt: skip
