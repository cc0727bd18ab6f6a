"""Which exclusive groups the explorer's hypotheses compile with."""

from __future__ import annotations

import pytest

from ltlx.config.registry import load_registry
from ltlx.train.explore import hypothesis_groups

COLOURS = (("blue", "green", "magenta", "yellow"),)


@pytest.mark.parametrize(
    ("overrides", "groups"),
    [
        ([], ()),  # the default: evaluations read goals one zone at a time, training does not
        (["task_graph.exclusive=false", "task_graph.exclusive_in_training=true"], ()),
        (["task_graph.exclusive_in_training=true"], COLOURS),
        (["task_graph.exclusive=true", "task_graph.exclusive_in_training=false"], ()),
    ],
)
def test_training_reads_goals_one_zone_at_a_time_only_where_asked(overrides: list[str], groups: tuple) -> None:
    config = load_registry().experiment("zones-deepltl", overrides)
    assert hypothesis_groups(config) == groups
