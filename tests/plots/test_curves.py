"""Figure 3 / Figure 4 style curves: panels, one line per method, x data = the evaluated steps."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ltlx.eval.results_csv import COLUMNS
from ltlx.plots.curves import plot_learning_curves, plot_minigrid_figure


def _df(spec: dict[tuple[str, str], dict[int, str]]) -> pd.DataFrame:
    """{(method, run): {env_step: outcomes}} with outcomes 's' success / 'f' failure per episode."""
    rows = []
    for (method, run), points in spec.items():
        for step, outcomes in points.items():
            for e, o in enumerate(outcomes):
                rows.append(dict(zip(COLUMNS, (run, method, 0, step, "avoidance", f"t{e}", e, e, o == "s", False, 9, 0.99**8 if o == "s" else 0.0), strict=True)))
    return pd.DataFrame(rows)


DATA = _df({
    ("ltlx", "l0"): {0: "ff", 5000: "sf", 10000: "ss"},
    ("ltlx", "l1"): {0: "ff", 5000: "ff", 10000: "sf"},
    ("gcrl-ltl", "g0"): {2500: "ff", 7500: "sf"},
    ("random", "random"): {0: "fsff"},
})  # fmt: skip


def _curve_lines(ax):  # type: ignore[no-untyped-def]
    return {line.get_label(): line for line in ax.get_lines()}


def test_figure3_has_two_panels_one_line_per_method_at_the_evaluated_steps() -> None:
    fig = plot_learning_curves(DATA)
    assert [ax.get_title() for ax in fig.axes] == ["success rate", "discounted return"]
    for ax in fig.axes:
        lines = _curve_lines(ax)
        assert set(lines) == {"ltlx", "gcrl-ltl", "random (untrained reference)"}
        assert lines["ltlx"].get_xdata().tolist() == [0, 5000, 10000]
        assert lines["gcrl-ltl"].get_xdata().tolist() == [2500, 7500]
        assert len(ax.collections) == 2  # one bootstrap band per trained method
        assert ax.get_xlabel() == "env steps"
    success = _curve_lines(fig.axes[0])
    assert success["ltlx"].get_ydata().tolist() == pytest.approx([0.0, 0.25, 0.75])  # mean over the two runs
    assert list(success["random (untrained reference)"].get_ydata()) == pytest.approx([0.25, 0.25])
    ret = _curve_lines(fig.axes[1])
    assert ret["gcrl-ltl"].get_ydata().tolist() == pytest.approx([0.0, 0.5 * 0.99**8])


def test_single_metric_and_band_bounds() -> None:
    fig = plot_learning_curves(DATA, metrics=("success_rate",))
    assert len(fig.axes) == 1
    band = fig.axes[0].collections[0]
    verts = np.concatenate([p.vertices for p in band.get_paths()])
    assert verts[:, 1].min() >= 0.0 and verts[:, 1].max() <= 1.0


def test_figure4_rendering_and_success_rate() -> None:
    image = np.zeros((8, 8, 3), dtype=np.uint8)
    fig = plot_minigrid_figure(DATA[DATA["method"] != "random"], rendering=image)
    assert len(fig.axes) == 2 and fig.axes[0].get_images() and fig.axes[1].get_title() == "success rate"
    assert set(_curve_lines(fig.axes[1])) == {"ltlx", "gcrl-ltl"}
    assert len(plot_minigrid_figure(DATA).axes) == 1


def test_empty_data_is_refused() -> None:
    with pytest.raises(ValueError, match="no evaluation rows"):
        plot_learning_curves(DATA.iloc[0:0])
