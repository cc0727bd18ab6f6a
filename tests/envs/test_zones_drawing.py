"""Top-down matplotlib pictures: zones land where the layout puts them, in their colours."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ltlx.envs.zones.drawing import draw_layout, figure_png

LAYOUT = {
    "robot_pos": [-1.0, 1.0],
    "robot_yaw": 0.5,
    "zones": {"J": [[-1.5, -1.5], [1.5, 1.5]], "R": [[1.0, -1.0], [0.0, -1.8]], "W": [[0.0, 0.5], [-1.8, 0.0]], "Y": [[1.8, 0.0], [-0.5, -0.5]]},
}


def _pixel(fig, xy) -> np.ndarray:
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    img = np.asarray(canvas.buffer_rgba())
    col, row_up = fig.axes[0].transData.transform(xy)
    return img[img.shape[0] - int(round(row_up)), int(round(col)), :3].astype(int)


def test_zone_colours_at_their_centres_and_trajectory_drawn():
    trajectory = np.array([[-1.0, 1.0], [0.0, 1.2], [1.0, 1.0]])
    fig = draw_layout(LAYOUT, trajectory=trajectory, title="!J U \"W\"")
    red = _pixel(fig, (1.0, -1.0))
    yellow = _pixel(fig, (1.8, 0.0))
    black = _pixel(fig, (-1.5, -1.5))
    floor = _pixel(fig, (1.0, -0.3))
    assert red[0] > 200 and red[1] < 150 and red[2] < 150
    assert yellow[0] > 200 and yellow[1] > 200 and yellow[2] < 150
    assert black.max() < 150
    assert floor.min() > 240  # empty floor stays white
    line = fig.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_xydata(), trajectory)
    assert fig.axes[0].get_title() == '!J U "W"'


def test_png_bytes_and_deepltl_variant():
    png = figure_png(draw_layout(LAYOUT | {"zones": {"blue": [[0.0, 0.0], [1.0, 1.0]]}}, variant="deepltl"), dpi=50)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000
    fig = draw_layout({**LAYOUT, "zones": {"blue": [[0.0, 0.0], [1.0, 1.0]]}}, variant="deepltl")
    blue = _pixel(fig, (0.0, 0.0))
    assert blue[2] > 200 and blue[0] < 150
    assert fig.axes[0].get_xlim()[1] > 3.5  # DeepLTL's arena reaches its ±3.5 visual walls
