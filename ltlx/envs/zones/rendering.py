"""`render_mode="rgb_array"` through MuJoCo's offscreen renderer, from a top-down camera.

MuJoCo picks its OpenGL backend from `MUJOCO_GL` when `mujoco` is first imported (glfw needs a
display; `egl` or `osmesa` work headless). If none can create a context, `make_renderer` raises a
RuntimeError that says so, rather than MuJoCo's lower-level message. For pictures that need no
OpenGL at all, use `ltlx.envs.zones.drawing` (matplotlib).
"""

from __future__ import annotations

import os

import mujoco
import numpy as np

from ltlx.envs.zones.model import ZONE_Z, zone_geom_ids
from ltlx.envs.zones.sim import RobotBatch


class _TopDownRenderer:
    """A MuJoCo renderer plus a scratch `MjData`, so rendering never touches the simulated state."""

    def __init__(self, model: mujoco.MjModel, height: int, width: int) -> None:
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.scratch = mujoco.MjData(model)

    def close(self) -> None:
        self.renderer.close()


def make_renderer(model: mujoco.MjModel, height: int, width: int) -> _TopDownRenderer:
    """A renderer for `model`; RuntimeError naming MUJOCO_GL if no OpenGL context can be made."""
    try:
        return _TopDownRenderer(model, height, width)
    except Exception as err:  # MuJoCo raises FatalError, AttributeError or OSError depending on backend
        backend = os.environ.get("MUJOCO_GL", "<unset: glfw>")
        raise RuntimeError(
            f"MuJoCo could not create an OpenGL context (MUJOCO_GL={backend}): {err}. "
            "Set MUJOCO_GL=egl or MUJOCO_GL=osmesa before importing mujoco, "
            "or draw with ltlx.envs.zones.drawing instead."
        ) from err


def render_top_down(renderer: _TopDownRenderer, robots: RobotBatch, i: int) -> np.ndarray:
    """An (H, W, 3) uint8 image of robot `i` and its zones, seen from above."""
    model = robots.model
    # Zone discs never collide, so moving them in the model changes only what is drawn.
    for gid, (x, y) in zip(zone_geom_ids(model, robots.params), robots.zone_xy[i], strict=True):
        model.geom_pos[gid] = (x, y, ZONE_Z)
    scratch = renderer.scratch
    scratch.qpos[:] = robots.pose[i]
    mujoco.mj_forward(model, scratch)  # also places the camera and lights (mj_kinematics would not)
    renderer.renderer.update_scene(scratch, camera="top")
    return renderer.renderer.render()
