"""Drawings of infinite-horizon task graphs: accepting nodes, stay loops, ε-jumps, accepting cycles."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import pytest
from matplotlib.patches import Circle, FancyArrowPatch

from ltlx.plots.taskgraph import NODE_RADIUS, draw_task_graph
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.plan import lasso_path

pytestmark = pytest.mark.spot


@pytest.mark.parametrize("formula", ["GF a & GF b & G !c", "FG a & G !b"])
def test_infinite_graph_is_drawn_with_its_lasso_and_a_legend(formula: str) -> None:
    c = compile_formula(formula, infinite=True)
    g = c.task_graph
    plan = lasso_path(g, weight=lambda e, goal: 1.0 if sum(v for _, v in goal.reach + goal.maintain) <= 1 else math.inf)
    fig = draw_task_graph(c, path=plan.nodes)
    ax = fig.axes[0]
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == len(g.edges) + 1  # stays and jumps included, and the initial arrow
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "planned lasso (prefix + cycle)" in labels and "accepting (Büchi) node, double ring; loop above: stay" in labels
    if g.acceptance == "ldba":
        assert any(t.get_text() == "ε" for t in ax.texts)
    rings = [p for p in ax.patches if isinstance(p, Circle) and p.radius < NODE_RADIUS]
    assert len(rings) == len(g.accepting_nodes)
    stays = [e for e in g.edges if e.stay]
    # Each stay is a loop above its node, labelled there.
    centres = {round(float(p.center[0]), 3): p.center for p in ax.patches if isinstance(p, Circle) and p.radius == NODE_RADIUS}
    stay_labels = [t for t in ax.texts if t.get_text().startswith("stay: ")]
    assert len(stay_labels) == len(stays) >= 1
    for t in stay_labels:
        x, y = t.get_position()
        below = [c for c in centres.values() if abs(c[0] - x) < NODE_RADIUS]
        assert below and y > max(c[1] for c in below) + NODE_RADIUS
    assert "infinite horizon" in ax.get_title()
    plt.close(fig)
