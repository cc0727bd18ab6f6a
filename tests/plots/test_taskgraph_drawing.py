"""The task-graph figure explains itself: arrowheads, a legend, labels clear of nodes and of each other."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.patches import Circle, FancyArrowPatch

from ltlx.plots.taskgraph import NODE_RADIUS, draw_task_graph
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import GoalSpace
from ltlx.taskgraph.plan import shortest_path

pytestmark = pytest.mark.spot

FORMULAS = ['!Y U ("W" & (!J U "R"))', "F (a & F b) & (!c U b)"]


@pytest.mark.parametrize("formula", FORMULAS)
def test_edges_are_arrows_ending_on_the_node_circles(formula: str) -> None:
    c = compile_formula(formula, GoalSpace.FULL)
    plan = shortest_path(c.task_graph)
    fig = draw_task_graph(c, path=plan.nodes)
    ax = fig.axes[0]
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == len(c.task_graph.edges) + 1  # every edge, and the initial arrow
    assert all("-|>" in str(a.get_arrowstyle()) or type(a.get_arrowstyle()).__name__ == "CurveFilledB" for a in arrows)
    centres = [p.center for p in ax.patches if isinstance(p, Circle) and p.radius == NODE_RADIUS]
    assert len(centres) == len(c.task_graph.nodes)
    for a in arrows:
        # Points on the drawn curves (data coordinates), the line and its arrowhead.
        points = [p for seg, _ in a.get_path().iter_bezier() for p in seg(np.linspace(0, 1, 25))]
        gaps = [min(math.dist(p, centre) for p in points) for centre in centres]
        assert min(gaps) >= 0.99 * NODE_RADIUS  # no part of the arrow, head included, hides under a node
        assert min(gaps) <= 1.1 * NODE_RADIUS  # and it ends on a node circle
    plt.close(fig)


@pytest.mark.parametrize("formula", FORMULAS)
def test_legend_names_path_violation_goal_and_rejecting(formula: str) -> None:
    c = compile_formula(formula, GoalSpace.FULL)
    fig = draw_task_graph(c, path=shortest_path(c.task_graph).nodes)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "planned path" in labels and "violation edge (never planned)" in labels
    assert "accepting (goal) node, double ring" in labels and "rejecting node" in labels
    plt.close(fig)


@pytest.mark.parametrize("formula", FORMULAS)
def test_edge_labels_are_clear_of_nodes_and_of_each_other(formula: str) -> None:
    c = compile_formula(formula, GoalSpace.FULL)
    fig = draw_task_graph(c, path=shortest_path(c.task_graph).nodes)
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    circles = [p.get_window_extent(renderer) for p in ax.patches if isinstance(p, Circle)]
    labels = [t.get_window_extent(renderer) for t in ax.texts if t.get_fontsize() == 7]
    assert len(labels) == len(c.task_graph.edges)
    for i, box in enumerate(labels):
        assert not any(box.overlaps(circle) for circle in circles), ax.texts
        assert not any(box.overlaps(other) for other in labels[i + 1 :])
    plt.close(fig)
