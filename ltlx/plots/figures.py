"""A suite's learning-curve figure as `ltlx plot` draws it (Figure 3 for ZoneEnv and the toy grids,
Figure 4 for MiniGrid), shared by `ltlx plot` and the sweep's comparison, and its crash-safe saving.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ltlx.config.schema import TaskSuite
from ltlx.files import atomic_path

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd
    from matplotlib.figure import Figure


def first_layout_rendering(suite: TaskSuite) -> np.ndarray | None:
    """The env of the suite's first task on its layout, rendered (Figure 4's left panel)."""
    import gymnasium as gym
    import numpy as np

    import ltlx.envs.registry  # noqa: F401  (registers the ids)
    from ltlx.envs.catalog import env_info

    env = gym.make(env_info(suite.env).gym_id, render_mode="rgb_array")
    try:
        env.reset(seed=suite.tasks[0].layout_seed)
        frame = env.render()
    finally:
        env.close()
    return np.asarray(frame) if frame is not None else None


def suite_figure(
    df: pd.DataFrame, suite: TaskSuite | None, *, metrics: Sequence[str] = (), title: str, rendering: bool = True, seed: int = 0
) -> Figure:
    """MiniGrid with no metric chosen: the layout beside the success rate (Figure 4); otherwise one
    panel per metric, success rate and discounted return by default (Figure 3; infinite-horizon
    rows: accepting visits and violation rate, `curves.default_metrics`)."""
    from ltlx.plots.curves import default_metrics, plot_learning_curves, plot_minigrid_figure

    if suite is not None and suite.env == "minigrid" and not metrics:
        return plot_minigrid_figure(df, rendering=first_layout_rendering(suite) if rendering else None, title=title, seed=seed)
    chosen = tuple(metrics) if metrics else default_metrics(df)
    return plot_learning_curves(df, metrics=chosen, title=title, seed=seed)


def save_figure(fig: Figure, out: Path) -> None:
    """Write the figure in the format of `out`'s suffix; a reader never sees half a file."""
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format=out.suffix.lstrip(".").lower(), dpi=150, bbox_inches="tight")
