"""ZoneEnv as a batched `gymnasium.vector.VectorEnv`: N robots, one `MjModel`, one process.

`gymnasium.make_vec("ltlx/Zones-v0", num_envs=N)` returns this class (it is the ids'
`vector_entry_point`). Sub-env i behaves exactly like a single `ZoneEnv` reset with seed
`seed + i` (or `seed[i]` for a list), stepped with the same actions and reset the same way when
its episode ends: same layouts, same physics calls, same numpy code for observations and labels.

## Autoreset
The mode is chosen at construction (`autoreset_mode`) and published as
`metadata["autoreset_mode"]`:

- `NEXT_STEP` (default, gymnasium's default): the step that ends an episode returns its last
  observation; the *next* `step` call ignores that sub-env's action, resets it, and returns the
  reset observation with reward 0, terminated = truncated = False.
- `SAME_STEP`: the ending step resets at once and returns the new episode's first observation;
  the last observation and label are in `info["final_obs"]` (N, obs_dim) and
  `info["final_info"]["label"]` (N, P), valid where `info["_final_obs"]` is True.
- `DISABLED`: nothing resets by itself; call `reset(options={"reset_mask": mask})`. Stepping a
  sub-env whose episode ended raises.

## Info
`info["label"]`: (N, P) bool in `propositions` order (`info["_label"]`: which rows are set,
all True after a step). DeepLTL's variant adds `info["out_of_bounds"]` (N,) bool.

## Reset options
`seed`: None, an int (sub-env i gets seed + i) or a list of N ints/None. `options`: the single
env's layout keys (`robot_pos`, `robot_yaw`, `zones`) apply to every reset sub-env;
`"layouts": [dict | None] * N` gives each sub-env its own; `"reset_mask"` (N,) bool resets only
those sub-envs (the others keep running and their observation rows are returned unchanged).

The time limit (`max_episode_steps`, 1000 from the registry) is counted here, per sub-env.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ltlx.envs.zones.env import ACTION_SPACE, observation_space
from ltlx.envs.zones.layout import sample_layout
from ltlx.envs.zones.params import variant_params
from ltlx.envs.zones.sim import RobotBatch

_LAYOUT_KEYS = frozenset({"robot_pos", "robot_yaw", "zones"})


class ZoneVectorEnv(VectorEnv):
    """N ZoneEnv robots stepped together; see the module docstring for autoreset and info."""

    def __init__(
        self,
        num_envs: int,
        variant: str = "ltl2action",
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
    ) -> None:
        """
        Args:
            num_envs: number of robots N.
            variant: "ltl2action" or "deepltl", as for `ZoneEnv`.
            max_episode_steps: truncation length; None uses the variant's 1000.
            autoreset_mode: NEXT_STEP, SAME_STEP or DISABLED (enum or its string value).
            render_mode: only None; render a single `ZoneEnv` for pictures.
        """
        if render_mode is not None:
            raise ValueError("ZoneVectorEnv does not render; use a single ZoneEnv or ltlx.envs.zones.drawing")
        self.params = variant_params(variant)
        self.propositions: tuple[str, ...] = self.params.propositions
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps if max_episode_steps is not None else self.params.max_episode_steps
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": []}
        self.render_mode = None
        self.single_observation_space = observation_space(self.params)
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._robots = RobotBatch(self.params, num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._ended = np.zeros(num_envs, dtype=bool)  # episode ended, reset still pending
        self._obs = np.zeros((num_envs, self.params.obs_dim))
        self._labels = np.zeros((num_envs, len(self.propositions)), dtype=bool)
        self._all = np.ones(num_envs, dtype=bool)

    # gymnasium API ----------------------------------------------------------------------------

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = self._seed_list(seed)
        if isinstance(seed, int):
            super().reset(seed=seed)
        opts = dict(options or {})
        mask = opts.pop("reset_mask", None)
        if mask is None:
            mask = self._all
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({self.num_envs},)")
        layouts = opts.pop("layouts", None)
        if layouts is not None and len(layouts) != self.num_envs:
            raise ValueError(f"options['layouts'] needs {self.num_envs} entries, got {len(layouts)}")
        if set(opts) - _LAYOUT_KEYS:
            raise ValueError(f"unknown reset options {sorted(set(opts) - _LAYOUT_KEYS)}")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
            fixed = {**opts, **((layouts[i] or {}) if layouts is not None else {})}
            self._reset_one(int(i), fixed)
        self._observe()
        return self._obs, self._info(mask)

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        rewards = np.zeros(self.num_envs)
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            pending = self._ended.copy()
            for i in np.flatnonzero(pending):
                self._reset_one(int(i), {})
            active = ~pending
            self._robots.step(actions, None if not pending.any() else active)
        else:
            if self.autoreset_mode is AutoresetMode.DISABLED and self._ended.any():
                raise RuntimeError(
                    f"sub-envs {np.flatnonzero(self._ended).tolist()} ended; reset them with "
                    "reset(options={'reset_mask': mask}) before stepping (autoreset_mode=DISABLED)"
                )
            active = self._all
            self._robots.step(actions)
        self._elapsed[active] += 1
        self._observe()
        terminated = self._robots.out_of_bounds() & active
        truncated = (self._elapsed >= self.max_episode_steps) & active  # as TimeLimit: may coincide with terminated
        self._ended = terminated | truncated
        info = self._info(self._all)
        if self.autoreset_mode is AutoresetMode.SAME_STEP and self._ended.any():
            ended = self._ended.copy()
            final_obs = np.where(ended[:, None], self._obs, 0.0)
            final_label = self._labels & ended[:, None]
            for i in np.flatnonzero(ended):
                self._reset_one(int(i), {})
            self._ended[:] = False
            self._observe()
            info = self._info(self._all)
            info.update(
                final_obs=final_obs,
                _final_obs=ended,
                final_info={"label": final_label, "_label": ended.copy()},
                _final_info=ended.copy(),
            )
        return self._obs, rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self._robots.datas.clear()

    # ltlx API ---------------------------------------------------------------------------------

    def layout(self, i: int) -> dict[str, Any]:
        """Sub-env `i`'s current layout, in the format `reset(options=...)` accepts."""
        return self._robots.layout_dict(i)

    @property
    def robot_pos(self) -> np.ndarray:
        """(N, 2) robot centres in metres (a copy)."""
        return self._robots.pose[:, :2].copy()

    # internals --------------------------------------------------------------------------------

    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, int | np.integer):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed list needs {self.num_envs} entries, got {len(seeds)}")
        return seeds

    def _reset_one(self, i: int, fixed: dict[str, Any]) -> None:
        rng = self._rngs[i]
        if rng is None:  # first episode of a sub-env that was never reset explicitly
            rng = self._rngs[i] = seeding.np_random()[0]
        self._robots.place(i, sample_layout(rng, self.params, fixed))
        self._elapsed[i] = 0
        self._ended[i] = False

    def _observe(self) -> None:
        # observe() allocates fresh arrays, so returning them hands out no internal buffer.
        self._obs, self._labels = self._robots.observe()

    def _info(self, mask: np.ndarray) -> dict[str, Any]:
        info: dict[str, Any] = {"label": self._labels, "_label": mask.copy()}
        if self.params.out_of_bounds is not None:
            info["out_of_bounds"] = self._robots.out_of_bounds()
            info["_out_of_bounds"] = mask.copy()
        return info
