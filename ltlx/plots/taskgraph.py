"""A task graph drawn in the style of the paper's Figure 2 (matplotlib; no Graphviz needed).

Nodes are laid out in columns by their distance from the initial node. Every edge is a quadratic
Bézier arrow that starts and ends on the node circles, so its arrowhead is visible. Plannable
edges are solid black, the planned path blue and thicker, violation edges (into rejecting states)
dashed red, edges whose goals were all dropped by the goal space or pruned by the caller dashed
grey. Each edge label is placed at the first point along its curve where it overlaps no node, no
node label and no label placed before it. A legend under the graph names every style used.

Infinite-horizon graphs: accepting nodes have the goal nodes' double ring, edges on accepting
cycles are green, a stay edge (remain in an accepting node) is a loop above its node, and an
LDBA's ε-jumps are dotted and labelled ε; the planned lasso is blue like a path.

Graphviz would lay the graph out by itself, but it needs a system binary (or a C build for
pygraphviz) that a plain `pip install` cannot provide, so the placement here is done by hand.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, FancyArrowPatch  # noqa: E402
from matplotlib.path import Path  # noqa: E402
from matplotlib.text import Text  # noqa: E402
from matplotlib.transforms import Bbox  # noqa: E402

from ltlx.taskgraph.compile import CompiledFormula  # noqa: E402

__all__ = ["NODE_RADIUS", "draw_task_graph"]

NODE_RADIUS = 0.38
"""Node circle radius in data units (columns are 4.0 apart, rows 2.6)."""

_LABEL_SPOTS = (0.5, 0.38, 0.62, 0.28, 0.72, 0.2, 0.8)
"""Where along an edge (Bézier parameter t) its label may go, in order of preference."""

_LABEL_MARGIN_PX = 4.0
"""Clearance kept around each label (display pixels): its white background box reaches past the text."""

_STYLES = {
    "path": {"color": "tab:blue", "lw": 2.2, "linestyle": "-"},
    "plannable": {"color": "black", "lw": 1.2, "linestyle": "-"},
    "violation": {"color": "tab:red", "lw": 1.0, "linestyle": "--"},
    "pruned": {"color": "grey", "lw": 1.0, "linestyle": "--"},
    "cycle": {"color": "tab:green", "lw": 1.6, "linestyle": "-"},
    "epsilon": {"color": "black", "lw": 1.2, "linestyle": ":"},
}


def _layers(c: CompiledFormula) -> dict[int, tuple[int, int]]:
    """(column, row) per node: the initial node on the left, other nodes by BFS depth, goal nodes
    in the last column, rejecting nodes on an extra bottom row (so violation edges point down)."""
    a, g = c.automaton, c.task_graph
    depth = {a.initial: 0}
    frontier = [a.initial]
    while frontier:
        nxt = []
        for n in frontier:
            for e in a.out_edges(n):
                if e.dst not in depth:
                    depth[e.dst] = depth[n] + 1
                    nxt.append(e.dst)
        frontier = sorted(nxt)
    middle = [q for q in range(a.num_states) if q not in g.goal_nodes and q not in g.rejecting]
    last = max((depth.get(q, 0) for q in middle), default=0) + 1
    columns: dict[int, list[int]] = {}
    for q in middle:
        columns.setdefault(depth.get(q, last - 1), []).append(q)
    for q in sorted(g.goal_nodes):
        columns.setdefault(last, []).append(q)
    layout = {q: (col, row) for col, qs in columns.items() for row, q in enumerate(sorted(qs))}
    bottom = max((row for _, row in layout.values()), default=-1) + 1
    for i, q in enumerate(sorted(g.rejecting - g.goal_nodes)):
        layout[q] = (max(1, last // 2) + i, bottom)
    return layout


def _bezier(p0: tuple[float, float], c: tuple[float, float], p2: tuple[float, float], t: float) -> tuple[float, float]:
    u = 1.0 - t
    return (u * u * p0[0] + 2 * u * t * c[0] + t * t * p2[0], u * u * p0[1] + 2 * u * t * c[1] + t * t * p2[1])


def _toward(p: tuple[float, float], q: tuple[float, float], dist: float) -> tuple[float, float]:
    dx, dy = q[0] - p[0], q[1] - p[1]
    norm = math.hypot(dx, dy) or 1.0
    return (p[0] + dist * dx / norm, p[1] + dist * dy / norm)


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    ax_, ay, bx, by = a[0], a[1], b[0], b[1]
    length2 = (bx - ax_) ** 2 + (by - ay) ** 2 or 1.0
    t = max(0.0, min(1.0, ((p[0] - ax_) * (bx - ax_) + (p[1] - ay) * (by - ay)) / length2))
    return math.hypot(p[0] - (ax_ + t * (bx - ax_)), p[1] - (ay + t * (by - ay)))


def _overlap(box: Bbox, others: list[Bbox]) -> float:
    """Total area of `box` covered by `others` (display units)."""
    total = 0.0
    for o in others:
        w = min(box.x1, o.x1) - max(box.x0, o.x0)
        h = min(box.y1, o.y1) - max(box.y0, o.y0)
        if w > 0 and h > 0:
            total += w * h
    return total


def draw_task_graph(
    c: CompiledFormula,
    weights: Mapping[tuple[int, int], float] | None = None,
    pruned: Collection[tuple[int, int]] = (),
    path: Collection[int] = (),
) -> Figure:
    """Figure 2 style drawing of `c.task_graph`; the planned `path` (node sequence) is drawn in blue."""
    g = c.task_graph
    grid = _layers(c)
    n_cols = max(col for col, _ in grid.values()) + 1
    n_rows = max(row for _, row in grid.values()) + 1
    xy = {q: (col * 4.0, -row * 2.6) for q, (col, row) in grid.items()}
    xs, ys = [p[0] for p in xy.values()], [p[1] for p in xy.values()]
    top_room = 2.0 if any(e.stay for e in g.edges) else 1.3  # stay loops rise above their node
    xlim, ylim = (min(xs) - 1.6, max(xs) + 1.6), (min(ys) - 1.4, max(ys) + top_room)
    # The graph's own height at equal aspect, plus room for the title (top) and legend (bottom).
    width = max(5.0, 3.6 * n_cols)
    graph_h = 0.96 * width * (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    top, bottom = 0.45, 0.8
    fig = plt.figure(figsize=(width, graph_h + top + bottom))
    # Fixed axes box (no tight_layout afterwards): label collisions are checked in display
    # coordinates, which must not move once the labels are placed.
    height = graph_h + top + bottom
    ax = fig.add_axes((0.02, bottom / height, 0.96, graph_h / height))
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.axis("off")
    kind = f", {g.acceptance} (infinite horizon)" if g.infinite else ""
    ax.set_title(f"{c.normalized}   [goal space: {g.goal_space.value}{kind}]", fontsize=10)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    ax.apply_aspect()

    radius = NODE_RADIUS
    planned = list(path)
    path_edges = set(zip(planned, planned[1:], strict=False))
    obstacles: list[Bbox] = []

    for n in g.nodes:
        x, y = xy[n.id]
        accepting = n.id in g.goal_nodes or n.id in g.accepting_nodes
        face = "lightgrey" if n.id in g.rejecting else ("honeydew" if accepting else "white")
        edge = "tab:blue" if n.id in planned else "black"
        circle = Circle((x, y), radius, fc=face, ec=edge, lw=1.5, zorder=3)
        ax.add_patch(circle)
        if accepting:
            ax.add_patch(Circle((x, y), radius * 0.82, fc="none", ec=edge, lw=1.0, zorder=4))
        ax.text(x, y, str(n.id), ha="center", va="center", fontsize=11, zorder=5)
        obstacles.append(circle.get_window_extent(renderer))
        node_label = ax.text(x, y - radius - 0.18, n.label, ha="center", va="top", fontsize=6, color="dimgrey", zorder=5)
        obstacles.append(node_label.get_window_extent(renderer))
    ix, iy = xy[g.initial]
    ax.add_patch(FancyArrowPatch((ix - radius - 0.8, iy), (ix - radius, iy), arrowstyle="-|>", mutation_scale=14, color="black", lw=1.2, shrinkA=0, shrinkB=0))

    edge_pairs = {(e.src, e.dst) for e in g.edges}
    drawn: set[tuple[int, int]] = set()
    styles_used: set[str] = set()

    def place_label(points: list[tuple[float, float]], text: str, s: dict) -> None:
        best: tuple[float, Text] | None = None
        for px, py in points:
            label = ax.text(px, py, text, fontsize=7, ha="center", va="center", color=s["color"], zorder=6,
                            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.9})  # fmt: skip
            box = label.get_window_extent(renderer).expanded(1.0, 1.0).padded(_LABEL_MARGIN_PX)
            cost = _overlap(box, obstacles)
            if best is None or cost < best[0]:
                if best is not None:
                    best[1].remove()
                best = (cost, label)
            else:
                label.remove()
            if cost == 0.0:
                break
        assert best is not None
        obstacles.append(best[1].get_window_extent(renderer).padded(_LABEL_MARGIN_PX))

    def loop(node: int, text: str, style: str) -> None:
        """A stay edge: a loop above the node, from its upper left to its upper right."""
        styles_used.add(style)
        x, y = xy[node]
        s = _STYLES[style]
        start, end = (x - 0.6 * radius, y + 0.8 * radius), (x + 0.6 * radius, y + 0.8 * radius)
        curve = Path([start, (x - 1.1, y + 1.5), (x + 1.1, y + 1.5), end], [Path.MOVETO, Path.CURVE4, Path.CURVE4, Path.CURVE4])
        ax.add_patch(FancyArrowPatch(path=curve, arrowstyle="-|>", mutation_scale=12, shrinkA=0, shrinkB=0, zorder=2, **s))
        place_label([(x, y + 1.35), (x, y + 1.6), (x + 1.2, y + 1.2), (x - 1.2, y + 1.2)], text, s)

    def stay_loop(src: int, dst: int, text: str, style: str) -> None:
        loop(src, text, style)

    def arrow(src: int, dst: int, text: str, style: str) -> None:
        styles_used.add(style)
        reverse = (dst, src) in drawn or (dst, src) in edge_pairs
        (x0, y0), (x1, y1) = xy[src], xy[dst]
        # A straight edge that passes a third node would hide behind it: bend it well clear.
        crosses = any(_segment_distance(xy[q], xy[src], xy[dst]) < 2.0 * radius for q in xy if q not in (src, dst))
        bend = 0.35 if crosses else (0.25 if reverse else 0.08)
        drawn.add((src, dst))
        # matplotlib's arc3 control point: the chord's midpoint pushed sideways by bend × chord.
        ctrl = ((x0 + x1) / 2 + bend * (y1 - y0), (y0 + y1) / 2 - bend * (x1 - x0))
        start, end = _toward(xy[src], ctrl, radius), _toward(xy[dst], ctrl, radius)
        s = _STYLES[style]
        curve = Path([start, ctrl, end], [Path.MOVETO, Path.CURVE3, Path.CURVE3])
        ax.add_patch(FancyArrowPatch(path=curve, arrowstyle="-|>", mutation_scale=14, shrinkA=0, shrinkB=0, zorder=2, **s))
        place_label([_bezier(start, ctrl, end, t) for t in _LABEL_SPOTS], text, s)

    for e in g.edges:
        text = "ε" if e.epsilon else "\n∨ ".join(("stay: " if e.stay else "") + str(goal) for goal in e.goals)
        if weights and (e.src, e.dst) in weights:
            text += f"\nw = {weights[(e.src, e.dst)]:.3g}"
        draw = stay_loop if e.stay else arrow
        if e.violation:
            draw(e.src, e.dst, text, "violation")
        elif (e.src, e.dst) in pruned:
            draw(e.src, e.dst, "pruned: " + text, "pruned")
        elif (e.src, e.dst) in path_edges:
            draw(e.src, e.dst, text, "path")
        elif (e.src, e.dst) in g.accepting_cycle_edges:
            draw(e.src, e.dst, text, "cycle")
        else:
            draw(e.src, e.dst, text, "epsilon" if e.epsilon else "plannable")
    for src, dst in sorted({(d.src, d.dst) for d in g.dropped} - edge_pairs):
        arrow(src, dst, "dropped", "pruned")

    names = {"path": "planned lasso (prefix + cycle)" if g.infinite else "planned path", "plannable": "plannable edge",
             "violation": "violation edge (never planned)", "pruned": "pruned / dropped edge",
             "cycle": "edge on an accepting cycle", "epsilon": "ε-jump (the policy's choice)"}  # fmt: skip
    handles = [Line2D([], [], label=names[k], **_STYLES[k]) for k in _STYLES if k in styles_used]
    handles.append(Line2D([], [], ls="none", marker="o", ms=11, mfc="white", mec="black", label="node: l_n(n) below"))
    if g.goal_nodes:
        handles.append(Line2D([], [], ls="none", marker="o", ms=11, mfc="honeydew", mec="black", label="accepting (goal) node, double ring"))
    if g.accepting_nodes:
        handles.append(Line2D([], [], ls="none", marker="o", ms=11, mfc="honeydew", mec="black", label="accepting (Büchi) node, double ring; loop above: stay"))
    if g.rejecting:
        handles.append(Line2D([], [], ls="none", marker="o", ms=11, mfc="lightgrey", mec="black", label="rejecting node"))
    fig.legend(handles=handles, loc="lower center", ncol=min(3, len(handles)), fontsize=7, frameon=False, bbox_to_anchor=(0.5, 0.0))
    return fig
