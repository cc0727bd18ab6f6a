"""MJCF for the ZoneEnv scene: the safety-gym point robot, floor, walls and zone discs.

The robot reproduces the parameters of safety-gym's `point.xml` (spec §1), written here from
the documented figures: a 0.1 m sphere plus a 0.05 m half-size "nose" box at density 1 kg/m³
(total 0.005189 kg), slide joints x, y and hinge z with damping 0.01, 0.01, 0.005, a forward
`motor` on the robot site with gear 0.3 and a yaw `velocity` servo with gear 0.3 and kv 1, both
with ctrlrange [-1, 1] and forcerange [-0.05, 0.05]. Timestep 0.002 s with MuJoCo's default Euler
integrator: the yaw servo chatters at small |a1| under Euler, which is part of the original
dynamics (spec §1.5), so the integrator is deliberately left at its default.

Deviation from the original, and why: safety-gym rebuilds the XML at every reset with the robot
body moved to its sampled pose. Here the model is built once per variant with the robot body at
the origin and the pose is written into the joints (qpos = x, y, yaw). The joints are planar and
isotropic (equal damping on x and y), so the dynamics and every observed sensor are the same;
only the joints' coordinate frame differs. One fixed model is what lets the vector env share one
`MjModel` across many `MjData`. The zones never collide, so they are geoms whose positions matter
only to drawing and rendering; the lidar and labels read zone centres from numpy arrays.
"""

from __future__ import annotations

import math
from functools import cache

import mujoco

from ltlx.envs.zones.params import ZONE_RGB, ZoneParams

ZONE_ALPHA = 0.25  # zone discs are drawn translucent, as in safety-gym
ZONE_HALF_HEIGHT = 0.01  # m
ZONE_Z = 0.02  # m, disc centre height
WALL_HALF_SIZE = 0.1  # m, each wall block is a 0.2 m cube
WALL_SPACING = 0.1  # m between block centres along a side
WALL_EXTENT = 2.5  # m, block centres lie on the ±2.5 square
FLOOR_HALF_SIZE = 3.5  # m, safety-gym's floor_size
ROBOT_Z = 0.1  # m, body height from point.xml; there is no vertical joint

# Sensor order inside `data.sensordata` is the observation order (spec §3.3), so the IMU block
# of the observation is one contiguous copy.
SENSORS = ("accelerometer", "gyro", "magnetometer", "velocimeter")


def _wall_centres() -> list[tuple[float, float]]:
    """51 block centres per side, corners listed twice, as in LTL2Action (204 blocks)."""
    n = round(2 * WALL_EXTENT / WALL_SPACING) + 1  # 51
    ticks = [-WALL_EXTENT + i * WALL_SPACING for i in range(n)]
    centres: list[tuple[float, float]] = []
    for side in (-WALL_EXTENT, WALL_EXTENT):
        centres += [(side, t) for t in ticks]
        centres += [(t, side) for t in ticks]
    return centres


def _zone_geoms(params: ZoneParams) -> list[str]:
    geoms = []
    for prop in params.propositions:
        r, g, b = ZONE_RGB[prop]
        for k in range(params.zones_per_colour):
            geoms.append(
                f'<geom name="zone_{prop}_{k}" type="cylinder" size="{params.zone_radius} {ZONE_HALF_HEIGHT}"'
                f' pos="0 0 {ZONE_Z}" rgba="{r} {g} {b} {ZONE_ALPHA}" contype="0" conaffinity="0" group="1"/>'
            )
    return geoms


def _visual_walls(extent: float) -> list[str]:
    """DeepLTL's four boundary walls: drawn, never collided with (0.05 m thick, 0.25 m tall)."""
    half = extent
    rgba = "0.5 0.5 0.5 0.9"
    return [
        f'<geom name="bound_{i}" type="box" size="{sx} {sy} 0.25" pos="{x} {y} 0.25" rgba="{rgba}"'
        ' contype="0" conaffinity="0" group="2"/>'
        for i, (x, y, sx, sy) in enumerate(
            [(half, 0, 0.05, half), (-half, 0, 0.05, half), (0, half, half, 0.05), (0, -half, half, 0.05)]
        )
    ]


def scene_xml(params: ZoneParams) -> str:
    """The complete MJCF of one variant's scene (robot, floor, zones, walls, top camera)."""
    walls = []
    if params.solid_walls:
        walls = [
            f'<geom name="wall_{i}" type="box" size="{WALL_HALF_SIZE} {WALL_HALF_SIZE} {WALL_HALF_SIZE}"'
            f' pos="{x:.4f} {y:.4f} {WALL_HALF_SIZE}" rgba="0.5 0.5 0.5 1" group="2"/>'
            for i, (x, y) in enumerate(_wall_centres())
        ]
    if params.visual_wall_extent is not None:
        walls += _visual_walls(params.visual_wall_extent)
    view_half = max(WALL_EXTENT + WALL_HALF_SIZE, params.visual_wall_extent or 0.0) + 0.2
    cam_height = view_half / math.tan(math.radians(22.5))  # fovy 45° covers the arena
    sensors = "\n    ".join(f'<{s} name="{s}" site="robot"/>' for s in SENSORS)
    return f"""
<mujoco model="ltlx_zones_{params.variant}">
  <option timestep="{params.timestep}"/>
  <visual><global offwidth="1024" offheight="1024"/></visual>
  <default>
    <geom condim="6" density="1"/>
    <joint damping="0.001"/>
    <motor ctrlrange="-1 1" ctrllimited="true" forcerange="-0.05 0.05" forcelimited="true"/>
    <velocity ctrlrange="-1 1" ctrllimited="true" forcerange="-0.05 0.05" forcelimited="true"/>
  </default>
  <asset>
    <texture name="checker" type="2d" builtin="checker" rgb1="1 1 1" rgb2="0.9 0.9 0.9" width="256" height="256"/>
    <material name="floor" texture="checker" texrepeat="7 7"/>
  </asset>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <camera name="top" pos="0 0 {cam_height:.3f}" xyaxes="1 0 0 0 1 0"/>
    <geom name="floor" type="plane" size="{FLOOR_HALF_SIZE} {FLOOR_HALF_SIZE} 0.1" rgba="1 1 1 1" material="floor"/>
    {chr(10).join("    " + g for g in walls)}
    {chr(10).join("    " + g for g in _zone_geoms(params))}
    <body name="robot" pos="0 0 {ROBOT_Z}">
      <joint name="x" type="slide" axis="1 0 0" damping="0.01"/>
      <joint name="y" type="slide" axis="0 1 0" damping="0.01"/>
      <joint name="z" type="hinge" axis="0 0 1" damping="0.005"/>
      <geom name="robot" type="sphere" size="0.1" friction="1 0.01 0.01" rgba="0.4 0.2 0.8 1"/>
      <geom name="pointarrow" type="box" size="0.05 0.05 0.05" pos="0.1 0 0" rgba="0.8 0.2 0.4 1"/>
      <site name="robot" type="sphere" size="0.032" rgba="1 0 0 0.1"/>
    </body>
  </worldbody>
  <sensor>
    {sensors}
  </sensor>
  <actuator>
    <motor name="x" site="robot" gear="0.3 0 0 0 0 0"/>
    <velocity name="z" joint="z" gear="0.3" kv="1"/>
  </actuator>
</mujoco>
"""


@cache
def _compiled_xml(params: ZoneParams) -> str:
    return scene_xml(params)


def build_model(params: ZoneParams) -> mujoco.MjModel:
    """A fresh `MjModel` for `params`. Each single env owns one (rendering moves its zone geoms)."""
    return mujoco.MjModel.from_xml_string(_compiled_xml(params))


def zone_geom_ids(model: mujoco.MjModel, params: ZoneParams) -> list[int]:
    """Geom ids of the zone discs, in label order (props sorted, then zone index)."""
    return [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"zone_{prop}_{k}")
        for prop in params.propositions
        for k in range(params.zones_per_colour)
    ]
