"""A task graph drawn in the style of the paper's Figure 2 (matplotlib; no Graphviz needed).

Nodes are laid out in columns by their distance from the initial node. Plannable edges are solid
and labelled with their goals; violation edges (into rejecting states) are dashed red; edges whose
goals were all dropped by the goal space, or pruned by the caller, are dashed grey. Optional edge
weights are printed under the goals.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle, FancyArrowPatch  # noqa: E402

from ltlx.taskgraph.compile import CompiledFormula  # noqa: E402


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


def draw_task_graph(
    c: CompiledFormula,
    weights: Mapping[tuple[int, int], float] | None = None,
    pruned: Collection[tuple[int, int]] = (),
    path: Collection[int] = (),
) -> Figure:
    """Figure 2 style drawing of `c.task_graph`; `path` nodes are outlined in blue."""
    g = c.task_graph
    pos_grid = _layers(c)
    n_cols = max(col for col, _ in pos_grid.values()) + 1
    n_rows = max(row for _, row in pos_grid.values()) + 1
    xy = {q: (col * 4.0, -row * 2.6) for q, (col, row) in pos_grid.items()}
    fig, ax = plt.subplots(figsize=(max(4.0, 3.4 * n_cols), max(3.0, 2.3 * n_rows + 1.2)))
    radius = 0.38
    planned_path = list(path)
    path_edges = set(zip(planned_path, planned_path[1:], strict=False))

    drawn: set[tuple[int, int]] = set()

    def arrow(src: int, dst: int, text: str, colour: str, dashed: bool, width: float) -> None:
        reverse = (dst, src) in drawn or (dst, src) in {(e.src, e.dst) for e in g.edges}
        # Edges that skip a column would cross the nodes in between: bend them more.
        skips = abs(pos_grid[src][0] - pos_grid[dst][0]) > 1 and pos_grid[src][1] == pos_grid[dst][1]
        bend = 0.35 if skips else (0.25 if reverse else 0.08)
        drawn.add((src, dst))
        patch = FancyArrowPatch(
            xy[src], xy[dst], arrowstyle="-|>", mutation_scale=14, color=colour, lw=width,
            linestyle="--" if dashed else "-", connectionstyle=f"arc3,rad={bend}",
            shrinkA=radius * 72 / 2.0, shrinkB=radius * 72 / 2.0,
        )  # fmt: skip
        ax.add_patch(patch)
        (x0, y0), (x1, y1) = xy[src], xy[dst]
        # Midpoint of matplotlib's arc3 Bézier: halfway from the chord's midpoint to its control point.
        mx, my = (x0 + x1) / 2 + bend * (y1 - y0) / 2, (y0 + y1) / 2 - bend * (x1 - x0) / 2
        ax.text(mx, my, text, fontsize=7, ha="center", va="center", color=colour,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85})  # fmt: skip

    for e in g.edges:
        text = "\n∨ ".join(str(goal) for goal in e.goals)
        if weights and (e.src, e.dst) in weights:
            text += f"\nw = {weights[(e.src, e.dst)]:.3g}"
        if e.violation:
            arrow(e.src, e.dst, text, "tab:red", True, 1.0)
        elif (e.src, e.dst) in pruned:
            arrow(e.src, e.dst, "pruned: " + text, "grey", True, 1.0)
        else:
            on_path = (e.src, e.dst) in path_edges
            arrow(e.src, e.dst, text, "tab:blue" if on_path else "black", False, 2.0 if on_path else 1.2)
    kept = {(e.src, e.dst) for e in g.edges}
    for src, dst in sorted({(d.src, d.dst) for d in g.dropped} - kept):
        arrow(src, dst, "dropped", "grey", True, 1.0)

    for n in g.nodes:
        x, y = xy[n.id]
        face = "lightgrey" if n.id in g.rejecting else ("honeydew" if n.id in g.goal_nodes else "white")
        edge = "tab:blue" if n.id in planned_path else "black"
        ax.add_patch(Circle((x, y), radius, fc=face, ec=edge, lw=1.5, zorder=3))
        if n.id in g.goal_nodes:
            ax.add_patch(Circle((x, y), radius * 0.82, fc="none", ec=edge, lw=1.0, zorder=4))
        ax.text(x, y, str(n.id), ha="center", va="center", fontsize=11, zorder=5)
        ax.text(x, y - radius - 0.22, n.label, ha="center", va="top", fontsize=6, color="dimgrey")
    ix, iy = xy[g.initial]
    ax.annotate("", xy=(ix - radius, iy), xytext=(ix - radius - 0.7, iy), arrowprops={"arrowstyle": "-|>"})

    xs = [p[0] for p in xy.values()]
    ys = [p[1] for p in xy.values()]
    ax.set_xlim(min(xs) - 1.4, max(xs) + 1.4)
    ax.set_ylim(min(ys) - 1.4, max(ys) + 1.2)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{c.normalized}   [goal space: {g.goal_space.value}]", fontsize=10)
    fig.tight_layout()
    return fig
