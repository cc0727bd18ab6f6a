"""A batch of point robots: N `MjData` sharing one `MjModel`, stepped in one process.

Both the single env (N = 1) and the vector env are built on this class, which is what makes
their trajectories identical: the same physics calls on the same model, and the same numpy code
for observations and labels.

One env step is (spec §11.2): clip the action to [−1, 1], write it to `ctrl`, run 10 × `mj_step`
(dt 0.002 s, Euler), then `mj_forward` so that the sensors describe the post-step state (as
safety-gym's `obs()` does), then read the 12 IMU values and the pose (qpos = x, y, yaw).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ltlx.envs.zones import sensors
from ltlx.envs.zones.layout import Layout
from ltlx.envs.zones.model import build_model
from ltlx.envs.zones.params import ZoneParams


class RobotBatch:
    """N robots in N layouts. State lives in MuJoCo; pose and IMU are mirrored into numpy arrays."""

    def __init__(self, params: ZoneParams, num_robots: int, model: mujoco.MjModel | None = None) -> None:
        if num_robots < 1:
            raise ValueError(f"num_robots must be >= 1, got {num_robots}")
        self.params = params
        self.model = model if model is not None else build_model(params)
        self.num_robots = num_robots
        self.datas = [mujoco.MjData(self.model) for _ in range(num_robots)]
        # Views into each MjData's buffers, fetched once: the binding builds a new numpy view on
        # every attribute access, which would cost ~0.3 µs each in the step loop.
        self._ctrl = [d.ctrl for d in self.datas]
        self._sensordata = [d.sensordata for d in self.datas]
        self._qpos = [d.qpos for d in self.datas]
        self.imu = np.zeros((num_robots, 12))
        """(N, 12) accelerometer, gyro, magnetometer, velocimeter after the last step or reset."""
        self.pose = np.zeros((num_robots, 3))
        """(N, 3) x (m), y (m), yaw (rad, unwrapped) after the last step or reset."""
        self.zone_xy = np.zeros((num_robots, params.n_zones, 2))
        """(N, Z, 2) zone centres in label order."""
        self.layouts: list[Layout | None] = [None] * num_robots
        self._step = mujoco.mj_step
        self._forward = mujoco.mj_forward

    def place(self, i: int, layout: Layout) -> None:
        """Start robot `i` at rest in `layout` (the equivalent of safety-gym rebuilding its world)."""
        data = self.datas[i]
        mujoco.mj_resetData(self.model, data)
        data.qpos[:] = (layout.robot_pos[0], layout.robot_pos[1], layout.robot_yaw)
        mujoco.mj_forward(self.model, data)
        self.imu[i] = self._sensordata[i]
        self.pose[i] = self._qpos[i]
        self.zone_xy[i] = layout.zone_array(self.params.propositions)
        self.layouts[i] = layout

    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> None:
        """Advance every robot (or those where `active` is True) by one env step.

        `actions` is (N, 2); rows of inactive robots are ignored. Non-finite actions raise,
        because MuJoCo would otherwise silently zero them.
        """
        acts = np.asarray(actions, dtype=np.float64).reshape(self.num_robots, 2)
        if not np.isfinite(acts).all():
            raise ValueError("ZoneEnv actions must be finite")
        acts = np.clip(acts, -1.0, 1.0)
        model, nstep, step, forward = self.model, self.params.frame_skip, self._step, self._forward
        indices = range(self.num_robots) if active is None else np.flatnonzero(active).tolist()
        ctrl, sens, qpos, datas, imu, pose = self._ctrl, self._sensordata, self._qpos, self.datas, self.imu, self.pose
        for i in indices:
            ctrl[i][:] = acts[i]
            step(model, datas[i], nstep)
            forward(model, datas[i])
            imu[i] = sens[i]
            pose[i] = qpos[i]

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """(obs (N, obs_dim), labels (N, P) bool) for the current state of every robot."""
        return sensors.observation(self.imu, self.pose[:, :2], self.pose[:, 2], self.zone_xy, self.params)

    def out_of_bounds(self) -> np.ndarray:
        """(N,) bool: DeepLTL's termination rule |x| ≥ bound or |y| ≥ bound; all False without a bound."""
        bound = self.params.out_of_bounds
        if bound is None:
            return np.zeros(self.num_robots, dtype=bool)
        return (np.abs(self.pose[:, :2]) >= bound).any(axis=1)

    def layout_dict(self, i: int) -> dict:
        """Robot `i`'s layout in the `reset(options=...)` format."""
        layout = self.layouts[i]
        if layout is None:
            raise RuntimeError("call reset() before asking for the layout")
        return layout.as_dict()

