"""`ltlx/MiniGrid-TwoKeysTwoDoors-v0`: the paper's sparse-reward MiniGrid task (§4.2, Figure 4)."""

from __future__ import annotations

import enum
from typing import Any, SupportsFloat

import numpy as np
from gymnasium import spaces
from minigrid.core.grid import Grid
from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX, STATE_TO_IDX
from minigrid.core.mission import MissionSpace
from minigrid.core.world_object import Door, Key
from minigrid.minigrid_env import MiniGridEnv

from ltlx.envs.minigrid.actions import Action
from ltlx.envs.minigrid.labels import PROPOSITIONS, label
from ltlx.envs.minigrid.views import BLOCK_WIDTH, MAP_HIGH, VIEW_CELLS, role_observation
from ltlx.envs.minigrid.layout import (
    GREEN_WALL_X,
    HEIGHT,
    RED_WALL_X,
    WIDTH,
    TwoKeysLayout,
    named_layout,
    sample_layout,
)

TASK_FORMULA = "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked"
"""The task, as a co-safe LTL formula over `PROPOSITIONS`; the env ends the episode when it holds."""

DEFAULT_MAX_STEPS = 250
"""Episode limit: optimal solutions take 13–39 steps (median 23) over reset seeds 0..999 (BENCHMARKS.md)."""

VIEW_SIZE = 7
"""Side of the agent's egocentric view, in cells (MiniGrid's default)."""


SYMBOLIC_HIGH = (max(OBJECT_TO_IDX.values()), max(COLOR_TO_IDX.values()), max(STATE_TO_IDX.values()))
"""Upper bounds of the symbolic view's three channels: object, colour and door-state indices."""

EMPTY_HANDS = len(COLOR_TO_IDX)
"""Colour channel of the agent's cell in the full observation when it carries nothing (one past
MiniGrid's colour indices; otherwise the channel holds the carried key's colour)."""

FULL_HIGH = (max(OBJECT_TO_IDX.values()), EMPTY_HANDS, max(max(STATE_TO_IDX.values()), 3))
"""Upper bounds of the full observation's channels (the agent's cell holds its direction, 0–3, in
the state channel)."""


class Observation(str, enum.Enum):
    """Observation modes: the paper's RGB image, MiniGrid's symbolic encoding of the same view for
    fast runs, that encoding followed by one map per proposition (`ltlx.envs.minigrid.views`), or
    the symbolic encoding of the whole grid (fully observed)."""

    RGB = "rgb"
    SYMBOLIC = "symbolic"
    ROLES = "roles"
    FULL = "full"


class TwoKeysTwoDoorsEnv(MiniGridEnv):
    """Two keys, two locked doors, a one-item inventory, and a sparse reward.

    ## Description
    A 13×7 grid of three rooms in a row (see `ltlx.envs.minigrid.layout`). The wall between the left
    and middle rooms has a locked red door, the wall between the middle and right rooms a locked
    green door. The agent starts in the left room next to the red key; the green key is in the left
    or middle room. Door rows, key cells, agent cell and direction are drawn per reset from the
    env's `np_random` (so `reset(seed=s)` fixes the layout), or fixed with `layout_seed=` /
    `layout=`. The inventory holds one item, so the agent must drop the red key after opening the
    red door to pick up the green key.

    ## Propositions
    `env.unwrapped.propositions` (from `ltlx.envs.catalog`), sorted: `facing_green_door`,
    `facing_green_key`, `facing_red_door`, `facing_red_key`, `facing_wall`, `green_door_unlocked`,
    `holding_green_key`, `holding_red_key`, `red_door_unlocked`. "Facing" means the cell in front of
    the agent holds that object; see `ltlx.envs.minigrid.labels.label`.

    ## Formula
    `F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked`
    (`TASK_FORMULA`).

    ## Reward
    1.0 on the step that completes the task, 0 otherwise. No shaping, no step penalty (the paper
    uses no shaping; discounting alone rewards short solutions).

    ## Termination
    Terminated when both keys have been held at some point of the episode and both doors are
    unlocked, i.e. when the task formula is satisfied. Truncated when `step_count >= max_steps`
    (default `DEFAULT_MAX_STEPS` = 250; optimal solutions need at most 39 on seeds 0..999).

    ## Registered IDs
    `ltlx/MiniGrid-TwoKeysTwoDoors-v0` (kwargs `observation`, `max_steps`, `layout_seed`, `layout`,
    `obs_tile_size`, `render_mode`).

    ## Observation
    * `observation="rgb"` (default, as in the paper): the agent's egocentric 7×7-cell view rendered
      as RGB, `Box(0, 255, (7·t, 7·t, 3), uint8)` with `t = obs_tile_size` (default 8, so 56×56×3).
      The agent sits at the bottom centre facing up; the carried key is drawn under the agent.
    * `observation="symbolic"`: MiniGrid's 7×7×3 encoding of the same view,
      `Box(0, 255, (7, 7, 3), uint8)`, indexed `[x, y]` with cells `(object, colour, state)`. The
      agent's own cell `[3, 6]` holds the carried object (key: `(5, colour, 0)`) or `(1, 0, 0)`
      when the hands are empty, so the inventory is part of the observation.
    * `observation="roles"`: that view flattened (147 values), followed per proposition by a 7×7
      map of the cells showing the object it names and three bits for the relation it names
      (facing, holding, unlocked; `ltlx.envs.minigrid.views`), `Box(0, high, (615,), uint8)`.
      These blocks are what `agent.dqn.goal_inputs: propositions` reads by role
      (`EnvInfo.proposition_blocks`).
    * `observation="full"`: the same encoding of the whole 13×7 grid, `Box(0, FULL_HIGH, (13, 7, 3),
      uint8)`, as MiniGrid's `FullyObsWrapper` gives it: the agent's cell reads `(10, c, direction)`,
      where `c` is the carried key's colour index or `EMPTY_HANDS`. The state is then Markov in the
      observation, which a memoryless policy needs to carry a key to a door it cannot see.

    ## Actions
    `Discrete(7)`, `ltlx.envs.minigrid.actions.Action`: 0 Forward, 1 Backward, 2 TurnLeft,
    3 TurnRight, 4 Pickup, 5 Dropoff, 6 Toggle, as listed in the paper. Forward, the turns, Pickup,
    Dropoff and Toggle have MiniGrid's semantics (toggling a locked door with the matching key
    unlocks *and* opens it; the key is kept). Backward moves one cell against the facing direction,
    keeping the direction, when that cell is empty or an open door; otherwise it does nothing.

    ## Info
    `info["label"]`, on reset and every step: the sorted tuple of true propositions.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        *,
        observation: str | Observation = Observation.RGB,
        max_steps: int = DEFAULT_MAX_STEPS,
        layout_seed: int | None = None,
        layout: TwoKeysLayout | str | None = None,
        obs_tile_size: int = 8,
        render_mode: str | None = None,
    ) -> None:
        """Build the env.

        Args:
            observation: "rgb" (the paper's setting), "symbolic" (about 3× faster per step),
                "roles" (symbolic, with a map per proposition) or "full" (symbolic, the whole grid).
            max_steps: episode limit (truncation); must be a positive int, as MiniGrid asserts.
            layout_seed: if given, every reset builds the layout sampled from this seed, whatever
                seed `reset` gets; this is how a task suite pins one layout per task.
            layout: if given, every reset builds exactly this layout (exclusive with `layout_seed`):
                a `TwoKeysLayout`, or the name of one in `NAMED_LAYOUTS` ("reference": the paper's
                single layout), which is how a YAML config fixes it.
            obs_tile_size: pixels per cell of the RGB observation.
            render_mode: None, "rgb_array" (full grid, 32 px tiles) or "human".
        """
        if layout is not None and layout_seed is not None:
            raise ValueError("give at most one of layout and layout_seed")
        if not isinstance(max_steps, int) or isinstance(max_steps, bool) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive int, got {max_steps!r}")
        if obs_tile_size < 1:
            raise ValueError(f"obs_tile_size must be positive, got {obs_tile_size}")
        if isinstance(layout, str):
            layout = named_layout(layout)
        self.observation_mode = Observation(observation)
        self.obs_tile_size = obs_tile_size
        if layout_seed is not None:
            # The same generator `reset(seed=layout_seed)` would seed, so both name one layout.
            layout = sample_layout(np.random.default_rng(layout_seed))
        self._fixed_layout = layout
        self.propositions: tuple[str, ...] = PROPOSITIONS
        self.layout: TwoKeysLayout | None = None
        self.red_door = Door("red", is_locked=True)
        self.green_door = Door("green", is_locked=True)
        self.red_key = Key("red")
        self.green_key = Key("green")
        self.held_colours: frozenset[str] = frozenset()
        """Colours of the keys held at some point of the current episode (the F holding_* part)."""
        super().__init__(
            mission_space=MissionSpace(mission_func=self._gen_mission),
            width=WIDTH,
            height=HEIGHT,
            max_steps=max_steps,
            agent_view_size=VIEW_SIZE,
            render_mode=render_mode,
        )
        self.actions = Action  # type: ignore[assignment]  # MiniGrid's enum lacks Backward
        self.action_space = spaces.Discrete(len(Action))
        if self.observation_mode is Observation.RGB:
            side = VIEW_SIZE * obs_tile_size
            self.observation_space = spaces.Box(0, 255, (side, side, 3), np.uint8)
        elif self.observation_mode is Observation.ROLES:
            view_high = np.broadcast_to(np.array(SYMBOLIC_HIGH, dtype=np.uint8), (VIEW_SIZE, VIEW_SIZE, 3)).reshape(-1)
            block_high = np.concatenate([np.full(VIEW_CELLS, MAP_HIGH), np.ones(BLOCK_WIDTH - VIEW_CELLS)]).astype(np.uint8)
            high = np.concatenate([view_high, np.tile(block_high, len(PROPOSITIONS))])
            self.observation_space = spaces.Box(np.zeros_like(high), high, high.shape, np.uint8)
        else:
            # Object, colour and state indices as MiniGrid encodes them; the tight bounds tell a
            # learner how many values each channel takes (e.g. for one-hot inputs).
            full = self.observation_mode is Observation.FULL
            shape = (WIDTH, HEIGHT, 3) if full else (VIEW_SIZE, VIEW_SIZE, 3)
            high = np.broadcast_to(np.array(FULL_HIGH if full else SYMBOLIC_HIGH, dtype=np.uint8), shape)
            self.observation_space = spaces.Box(np.zeros_like(high), high.copy(), shape, np.uint8)

    @staticmethod
    def _gen_mission() -> str:
        return "pick up the red and green keys and unlock both doors"

    # ------------------------------------------------------------------ layout

    def _gen_grid(self, width: int, height: int) -> None:
        layout = self._fixed_layout or sample_layout(self.np_random)
        self.layout = layout
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        self.grid.vert_wall(RED_WALL_X, 0, height)
        self.grid.vert_wall(GREEN_WALL_X, 0, height)
        # Fresh objects every reset: a toggled door or moved key must not leak into the next episode.
        self.red_door = Door("red", is_locked=True)
        self.green_door = Door("green", is_locked=True)
        self.red_key = Key("red")
        self.green_key = Key("green")
        self.put_obj(self.red_door, *layout.red_door)
        self.put_obj(self.green_door, *layout.green_door)
        self.put_obj(self.red_key, *layout.red_key)
        self.put_obj(self.green_key, *layout.green_key)
        self.agent_pos = layout.agent_pos
        self.agent_dir = layout.agent_dir
        self.mission = self._gen_mission()

    # --------------------------------------------------------------- episode

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.held_colours = frozenset()
        obs, _ = super().reset(seed=seed, options=options)
        return obs, {"label": label(self)}

    def step(self, action: int) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        # MiniGrid's step is reimplemented rather than called because its action enum has no
        # Backward and a `done` no-op; the object semantics (can_overlap, can_pickup, toggle)
        # are still MiniGrid's own methods, so the dynamics of the shared actions are identical.
        self.step_count += 1
        act = Action(action)
        fwd_pos = self.front_pos
        fwd_cell = self.grid.get(*fwd_pos)
        if act is Action.TURN_LEFT:
            self.agent_dir = (self.agent_dir - 1) % 4
        elif act is Action.TURN_RIGHT:
            self.agent_dir = (self.agent_dir + 1) % 4
        elif act is Action.FORWARD:
            if fwd_cell is None or fwd_cell.can_overlap():
                self.agent_pos = (int(fwd_pos[0]), int(fwd_pos[1]))
        elif act is Action.BACKWARD:
            back_pos = self.agent_pos - self.dir_vec
            back_cell = self.grid.get(*back_pos)
            if back_cell is None or back_cell.can_overlap():
                self.agent_pos = (int(back_pos[0]), int(back_pos[1]))
        elif act is Action.PICKUP:
            if fwd_cell is not None and fwd_cell.can_pickup() and self.carrying is None:
                self.carrying = fwd_cell
                fwd_cell.cur_pos = np.array([-1, -1])
                self.grid.set(*fwd_pos, None)
                self.held_colours = self.held_colours | {fwd_cell.color}
        elif act is Action.DROP:
            if fwd_cell is None and self.carrying is not None:
                self.grid.set(*fwd_pos, self.carrying)
                self.carrying.cur_pos = fwd_pos
                self.carrying = None
        elif act is Action.TOGGLE:
            if fwd_cell is not None:
                fwd_cell.toggle(self, fwd_pos)

        terminated = self.task_done
        reward = 1.0 if terminated else 0.0
        truncated = self.step_count >= self.max_steps
        if self.render_mode == "human":
            self.render()
        return self.gen_obs(), reward, terminated, truncated, {"label": label(self)}

    @property
    def task_done(self) -> bool:
        """Whether `TASK_FORMULA` holds on the episode so far."""
        return (
            len(self.held_colours) == 2 and not self.red_door.is_locked and not self.green_door.is_locked
        )

    def gen_obs(self) -> np.ndarray:  # type: ignore[override]  # an array, not MiniGrid's dict
        if self.observation_mode is Observation.RGB:
            return self.get_pov_render(self.obs_tile_size)
        if self.observation_mode is Observation.FULL:
            grid = self.grid.encode()
            held = EMPTY_HANDS if self.carrying is None else COLOR_TO_IDX[self.carrying.color]
            grid[self.agent_pos[0], self.agent_pos[1]] = (OBJECT_TO_IDX["agent"], held, self.agent_dir)
            return grid
        grid, vis_mask = self.gen_obs_grid()
        view = grid.encode(vis_mask)
        return role_observation(view) if self.observation_mode is Observation.ROLES else view
