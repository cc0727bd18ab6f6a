"""ZoneEnv as a single gymnasium env: `ltlx/Zones-v0` and `ltlx/ZonesDeepLTL-v0`.

## Description
A point robot (safety-gym's `point.xml` physics) drives on a floor with 8 circular zones, two
per colour. The env has no task and no reward of its own: tasks are LTL formulas over the zone
colours, handled by the LTL layer, which reads `info["label"]`.

## Propositions
`ltlx/Zones-v0`: J, R, W, Y (lower-case j, r, w, y accepted in formulas through the catalog).
`ltlx/ZonesDeepLTL-v0`: blue, green, magenta, yellow. A proposition holds when the robot centre
is within the zone radius (0.25 m; DeepLTL 0.4 m) of a zone of that colour. Zones never overlap,
so at most one proposition holds at a time.

## Observation
76 float64 values (80 for DeepLTL): IMU block, then one 16-bin pseudo-lidar per colour (see
`sensors.observation`).

## Actions
`Box(-1, 1, (2,), float32)`: a[0] forward thrust (saturates at |a0| ≥ 0.05, top speed 1.5 m/s),
a[1] yaw-rate command (≈ 3 rad/s at a[1] = 1). Each env step is 10 physics steps (0.02 s).

## Termination
Never for `Zones-v0` (solid walls keep the robot inside); DeepLTL's variant terminates when
|x| or |y| ≥ 3.3 (`info["out_of_bounds"]`). Both ids truncate at 1000 steps (`TimeLimit`).

## Reset options
`reset(seed=k)` always gives the same layout. `reset(options={"robot_pos": [x, y],
"robot_yaw": θ, "zones": {"J": [[x, y], [x, y]], ...}})` places those parts exactly and samples
the rest; `env.unwrapped.layout()` returns the current layout in that same format.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ltlx.envs.zones.layout import sample_layout
from ltlx.envs.zones.params import ZoneParams, variant_params
from ltlx.envs.zones.sim import RobotBatch


def observation_space(params: ZoneParams) -> gym.spaces.Box:
    """IMU values are unbounded; lidar and wall-sensor readings lie in [0, 1].

    float64 because that is what the sensors produce (safety-gym declared float32 but returned
    float64, which gymnasium's checker rejects).
    """
    low = np.zeros(params.obs_dim)
    high = np.ones(params.obs_dim)
    low[:12], high[:12] = -np.inf, np.inf
    return gym.spaces.Box(low, high, dtype=np.float64)


ACTION_SPACE = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)


def true_props(labels_row: np.ndarray, propositions: tuple[str, ...]) -> tuple[str, ...]:
    """One row of the (P,) bool label array as the sorted tuple of true propositions."""
    return tuple(p for p, on in zip(propositions, labels_row, strict=True) if on)


class ZoneEnv(gym.Env[np.ndarray, np.ndarray]):
    """One ZoneEnv robot. See the module docstring for the full description."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self, variant: str = "ltl2action", render_mode: str | None = None, width: int = 480, height: int = 480
    ) -> None:
        """
        Args:
            variant: "ltl2action" (`ltlx/Zones-v0`) or "deepltl" (`ltlx/ZonesDeepLTL-v0`).
            render_mode: None or "rgb_array" (MuJoCo's offscreen renderer, top-down camera).
            width, height: rendered image size in pixels.
        """
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.params = variant_params(variant)
        self.propositions: tuple[str, ...] = self.params.propositions
        self.render_mode = render_mode
        self.observation_space = observation_space(self.params)
        self.action_space = ACTION_SPACE
        self._robots = RobotBatch(self.params, 1)
        self._render_size = (height, width)
        self._renderer: Any = None

    # gymnasium API ----------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        layout = sample_layout(self.np_random, self.params, options)
        self._robots.place(0, layout)
        obs, labels = self._robots.observe()
        return obs[0], self._info(labels[0])

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        self._robots.step(np.asarray(action)[None])
        obs, labels = self._robots.observe()
        terminated = bool(self._robots.out_of_bounds()[0])
        return obs[0], 0.0, terminated, False, self._info(labels[0])

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        from ltlx.envs.zones.rendering import render_top_down

        if self._renderer is None:
            from ltlx.envs.zones.rendering import make_renderer

            self._renderer = make_renderer(self._robots.model, *self._render_size)
        return render_top_down(self._renderer, self._robots, 0)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ltlx API ---------------------------------------------------------------------------------

    def layout(self) -> dict[str, Any]:
        """This episode's initial layout, in the format `reset(options=...)` accepts."""
        return self._robots.layout_dict(0)

    @property
    def robot_pos(self) -> np.ndarray:
        """Current robot centre (x, y) in metres, world frame (a copy)."""
        return self._robots.pose[0, :2].copy()

    @property
    def robot_yaw(self) -> float:
        """Current heading in radians (unwrapped: turning keeps adding to it)."""
        return float(self._robots.pose[0, 2])

    def _info(self, labels_row: np.ndarray) -> dict[str, Any]:
        info: dict[str, Any] = {"label": true_props(labels_row, self.propositions)}
        if self.params.out_of_bounds is not None:
            info["out_of_bounds"] = bool(self._robots.out_of_bounds()[0])
        return info
