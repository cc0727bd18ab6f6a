"""Every cell of the paper's Table 1 (self-edge literal × out-edge literal → goal)."""

from __future__ import annotations

import pytest

from ltlx.taskgraph.build import edge_goal
from ltlx.taskgraph.goals import Goal

P, NOT_P, ABSENT = ("a", True), ("a", False), None

# (self literal, out literal) -> (reach, maintain) for proposition a; a conflicting literal on b keeps
# each pair disjoint, as in a deterministic automaton, and always becomes reach(b).
CELLS = [
    (P, P, {}, {"a": True}),
    (P, NOT_P, {"a": False}, {}),
    (P, ABSENT, {}, {"a": True}),
    (NOT_P, P, {"a": True}, {}),
    (NOT_P, NOT_P, {}, {"a": False}),
    (NOT_P, ABSENT, {}, {"a": False}),
    (ABSENT, P, {"a": True}, {}),
    (ABSENT, NOT_P, {"a": False}, {}),
    (ABSENT, ABSENT, {}, {}),
]


@pytest.mark.parametrize(("self_lit", "out_lit", "reach", "maintain"), CELLS)
def test_table_1_cell(self_lit, out_lit, reach, maintain) -> None:
    self_cube = tuple(sorted([("b", False)] + ([self_lit] if self_lit else [])))
    out_cube = tuple(sorted([("b", True)] + ([out_lit] if out_lit else [])))
    assert edge_goal(self_cube, out_cube) == Goal.of(reach={"b": True, **reach}, maintain=maintain)
