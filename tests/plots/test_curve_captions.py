"""Learning-curve figures say what their band is, and the return axis follows the data."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from ltlx.eval.results_csv import COLUMNS
from ltlx.plots.curves import band_caption, plot_learning_curves, plot_minigrid_figure


def _rows(method: str, run: str, points: dict[int, list[float]]) -> list[dict]:
    rows = []
    for step, returns in points.items():
        for e, r in enumerate(returns):
            rows.append(dict(zip(COLUMNS, (run, method, 0, step, "avoidance", f"t{e}", e, e, r > 0, False, 9, r), strict=True)))
    return rows


DF = pd.DataFrame(
    _rows("ltlx", "l0", {1000: [0.55, 0.6, 0.65], 2000: [0.8, 0.85, 0.9]})
    + _rows("ltlx", "l1", {1000: [0.5, 0.6, 0.7], 2000: [0.75, 0.8, 0.85]})
    + _rows("gcrl-ltl", "g0", {1000: [0.6, 0.62, 0.7], 2000: [0.7, 0.72, 0.8]})
)


def test_the_caption_says_over_what_each_band_is() -> None:
    caption = band_caption(DF, 0.95)
    assert "95% bootstrap band over runs: ltlx (2 runs)" in caption
    assert "one run, mean over episodes with a 95% bootstrap band over episodes: gcrl-ltl" in caption
    fig = plot_learning_curves(DF, title="suite avoidance")
    assert fig.get_suptitle() == f"suite avoidance\n{caption}"
    assert "(ltlx: 1 run)" not in fig.get_suptitle()
    mini = plot_minigrid_figure(DF[DF["method"] == "gcrl-ltl"])
    assert "over episodes" in mini.get_suptitle()
    plt.close("all")


def test_the_return_axis_follows_the_data_and_rates_keep_their_range() -> None:
    fig = plot_learning_curves(DF)
    success_ax, return_ax = fig.axes
    assert success_ax.get_ylim() == (-0.02, 1.02)
    low, high = return_ax.get_ylim()
    assert 0.4 < low < 0.6 and 0.85 < high <= 1.02  # around the curves (0.6–0.9), not the fixed [-1, 1]
    flat = pd.DataFrame(_rows("m", "r", {1000: [0.6] * 3, 2000: [0.6] * 3}))
    low, high = plot_learning_curves(flat, metrics=("discounted_return",)).axes[0].get_ylim()
    assert high - low >= 0.1 - 1e-9 and low < 0.6 < high  # a constant curve keeps a readable span
    plt.close("all")
