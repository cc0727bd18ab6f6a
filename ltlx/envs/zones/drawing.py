"""Top-down matplotlib pictures of a ZoneEnv layout and, optionally, a robot trajectory.

These need no OpenGL, so they work on any machine (CI, headless servers) where MuJoCo's
renderer may not. The functions are pure: they build and return a `Figure`; saving is the
caller's job (`figure_png` gives PNG bytes). The object-oriented `Figure` API is used instead of
pyplot so that no global figure state leaks between calls.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrow, Rectangle

from ltlx.envs.zones.model import WALL_EXTENT, WALL_HALF_SIZE
from ltlx.envs.zones.params import ZONE_RGB, ZoneParams, variant_params

ROBOT_RADIUS = 0.1  # m, the robot sphere


def draw_layout(
    layout: Mapping[str, Any],
    *,
    variant: str | ZoneParams = "ltl2action",
    trajectory: np.ndarray | None = None,
    legs: Sequence[tuple[str, np.ndarray]] = (),
    title: str | None = None,
    size_inches: float = 5.0,
) -> Figure:
    """Draw a layout (the dict of `env.unwrapped.layout()`) seen from above, x right, y up.

    Args:
        layout: {"robot_pos": [x, y], "robot_yaw": θ, "zones": {prop: [[x, y], ...]}}.
        variant: which ZoneEnv variant the layout belongs to (zone radius, walls, bounds): its
            name or its `ZoneParams`.
        trajectory: optional (T, 2) robot positions in metres, drawn as a line from a circle
            (start) to a cross (end).
        legs: optional (name, (T_k, 2) positions) pieces of one path, e.g. one per goal pursued:
            drawn in turn, one colour per distinct name, named in a legend below the arena
            (consecutive pieces should share their end and start points).
        title: optional axes title (e.g. the task formula).
        size_inches: width and height of the square figure.
    """
    params = variant if isinstance(variant, ZoneParams) else variant_params(variant)
    fig = Figure(figsize=(size_inches, size_inches + (0.25 * len({n for n, _ in legs}) if legs else 0.0)))
    ax = fig.add_subplot()
    if params.solid_walls:
        outer, inner = WALL_EXTENT + WALL_HALF_SIZE, WALL_EXTENT - WALL_HALF_SIZE
        ax.add_patch(Rectangle((-outer, -outer), 2 * outer, 2 * outer, color="0.55", zorder=0))
        ax.add_patch(Rectangle((-inner, -inner), 2 * inner, 2 * inner, color="white", zorder=0))
        lim = outer + 0.1
    else:
        assert params.out_of_bounds is not None
        b = params.out_of_bounds
        ax.add_patch(Rectangle((-b, -b), 2 * b, 2 * b, fill=False, ls="--", ec="0.4", zorder=0))
        lim = (params.visual_wall_extent or b) + 0.1
    for prop, centres in layout["zones"].items():
        rgb = ZONE_RGB[prop]
        for x, y in centres:
            ax.add_patch(Circle((x, y), params.zone_radius, fc=(*rgb, 0.6), ec="0.2", lw=0.8, zorder=1))
            ax.annotate(prop, (x, y), ha="center", va="center", fontsize=8, color="0.5", zorder=2)
    if trajectory is not None and len(trajectory) > 0:
        path = np.asarray(trajectory, dtype=float).reshape(-1, 2)
        ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=1.2, zorder=3)
        ax.plot(*path[0], marker="o", color="tab:blue", ms=5, zorder=4)
        ax.plot(*path[-1], marker="x", color="tab:blue", ms=7, mew=2, zorder=4)
    if legs:
        _draw_legs(ax, legs)
    x0, y0 = layout["robot_pos"]
    yaw = float(layout["robot_yaw"])
    ax.add_patch(Circle((x0, y0), ROBOT_RADIUS, fc="tab:purple", ec="k", lw=0.8, zorder=5))
    ax.add_patch(
        FancyArrow(x0, y0, 0.25 * np.cos(yaw), 0.25 * np.sin(yaw), width=0.03, color="k", zorder=6)
    )
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title, fontsize=9)
    if legs:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7, frameon=False, ncol=1)
    fig.tight_layout()
    return fig


def _draw_legs(ax: Any, legs: Sequence[tuple[str, np.ndarray]]) -> None:
    """The path's pieces, one colour per distinct name (tab10, in order of first appearance),
    each name in the legend once; a circle at the path's start, a cross at its end."""
    colours: dict[str, Any] = {}
    palette = matplotlib.colormaps["tab10"]
    for name, piece in legs:
        path = np.asarray(piece, dtype=float).reshape(-1, 2)
        first = name not in colours
        colour = colours.setdefault(name, palette(len(colours) % 10))
        ax.plot(path[:, 0], path[:, 1], color=colour, lw=1.4, zorder=3, label=name if first else None)
    start = np.asarray(legs[0][1], dtype=float).reshape(-1, 2)[0]
    end = np.asarray(legs[-1][1], dtype=float).reshape(-1, 2)[-1]
    ax.plot(*start, marker="o", color="k", ms=4, zorder=4)
    ax.plot(*end, marker="x", color="k", ms=8, mew=2, zorder=4)


def figure_png(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes (write them wherever the caller decides)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()
