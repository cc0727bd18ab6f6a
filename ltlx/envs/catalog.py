"""The environments ltlx knows, as plain data: short CLI name, gymnasium id, propositions.

This table is what `ltlx compile --env NAME` checks formulas against, so it must not import the
simulators themselves (MuJoCo, minigrid): the env classes read their propositions from here, and
`tests/envs` check that the two agree.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any


@dataclass(frozen=True, slots=True)
class EnvInfo:
    name: str
    """Short name used on the command line and in `experiments/` (`--env zones`)."""
    gym_id: str
    """The gymnasium id registered by `ltlx.envs`."""
    propositions: tuple[str, ...]
    """Sorted proposition names, the order of every label and goal vector for this env."""
    description: str
    aliases: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    """Other spellings accepted in formulas, mapped to the canonical proposition name."""
    input_scale: tuple[tuple[int, int, float], ...] = ()
    """(start, stop, factor): flat observation features [start, stop) that learners multiply by
    factor, to bring them to the range of the others (the env's observations stay as specified)."""

    distance_inputs: tuple[tuple[int, int, float], ...] = ()
    """(start, stop, span): flat observation features [start, stop) that read exp(−k · d) of a
    distance d (ZoneEnv's lidar, k its gain), with k · (the arena's largest distance) = span. With
    `agent.sac.distance_inputs` the networks read them as 1 + log(x) / span = 1 − d / (largest
    distance), clipped to [0, 1] (`FlatEncoder`)."""

    proposition_inputs: tuple[tuple[int, int], ...] = ()
    """Per proposition, in `propositions` order, the [start, stop) of the flat observation features
    that sense it, all of one shape (ZoneEnv: each colour's 16-bin lidar); empty if the
    observation has no such blocks. `agent.sac.goal_inputs: propositions` reads them by role."""

    proposition_inputs_by_observation: Mapping[str, tuple[tuple[int, int], ...]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    """For an env whose `observation` argument changes its features: the `proposition_inputs` of
    each mode that has them (MiniGrid's `roles`); the other modes have none."""

    exclusive: tuple[tuple[str, ...], ...] = ()
    """Groups of propositions of which at most one holds in any label the env gives (ZoneEnv's zones
    never overlap). `task_graph.exclusive` reads task-graph goals under this fact
    (`ltlx.taskgraph.build.exclusive_goal`). Empty: any combination may hold (MiniGrid: a key in
    hand in front of an open door)."""

    action_spans: tuple[float, ...] = ()
    """Box actions: per action dimension, the half-width of the command range over which the
    actuator responds; past it the actuator saturates and every command gives the same force.
    ZoneEnv's thrust saturates at |a0| = 0.05 (the motor's force range is ±0.05,
    `ltlx.envs.zones.model`), its turn command spans the whole range. Empty: every dimension responds over [-1, 1].
    `agent.sac.action_range: responsive` maps the actor's outputs onto these spans."""

    def observation_scale(self, obs_dim: int) -> tuple[float, ...] | None:
        """The per-feature input scale for a flat observation of `obs_dim` values; None if all ones."""
        return _per_feature(self.input_scale, obs_dim, 1.0)

    def distance_spans(self, obs_dim: int) -> tuple[float, ...] | None:
        """Per feature of a flat observation of `obs_dim` values: the span of a distance-coded
        input (`distance_inputs`), 0 for the others; None if the env has none."""
        return _per_feature(self.distance_inputs, obs_dim, 0.0)

    def proposition_blocks(self, env_kwargs: Mapping[str, Any]) -> tuple[tuple[int, int], ...]:
        """The per-proposition sensor blocks of the observation the env builds with `env_kwargs`."""
        if not self.proposition_inputs_by_observation:
            return self.proposition_inputs
        return self.proposition_inputs_by_observation.get(str(env_kwargs.get("observation")), ())

    def exclusive_groups(self) -> tuple[tuple[str, ...], ...]:
        """`exclusive`, or ValueError for an env that declares no such groups."""
        if not self.exclusive:
            raise ValueError(f"env {self.name!r} declares no propositions that exclude each other")
        return self.exclusive

    def canonical(self, name: str) -> str | None:
        """The canonical proposition for `name`, or None if this env has no such proposition."""
        if name in self.propositions:
            return name
        return self.aliases.get(name)


def _per_feature(ranges: tuple[tuple[int, int, float], ...], obs_dim: int, rest: float) -> tuple[float, ...] | None:
    """`obs_dim` values: each (start, stop, value) range's value over [start, stop), `rest` elsewhere;
    None when there are no ranges."""
    if not ranges:
        return None
    values = [rest] * obs_dim
    for start, stop, value in ranges:
        values[start:stop] = [value] * (stop - start)
    return tuple(values)


def _lower_case_aliases(props: tuple[str, ...]) -> Mapping[str, str]:
    return MappingProxyType({p.lower(): p for p in props if p.lower() != p})


_ZONE_COLOURS = ("J", "R", "W", "Y")
_ZONE_INPUT_SCALE = ((0, 3, 0.1),)
"""The accelerometer (features 0–2) reads up to ~15, its z being gravity (9.81); the other sensors
and the lidar read about ±3 at most, so learners see it times 0.1."""
_ARENA_DIAMETER = 7.0
"""Metres: about the largest distance between two points of either ZoneEnv arena (±2.5 placement
square, DeepLTL's ±3.3 bounds), the span of the distance-coded inputs."""
_ZONE_DISTANCE_INPUTS = ((12, 76, 1.0 * _ARENA_DIAMETER),)
"""The four lidars (features 12–75), exp(−d) of the distance to a zone centre (gain 1)."""
_DEEPLTL_DISTANCE_INPUTS = ((12, 76, 0.5 * _ARENA_DIAMETER), (76, 80, _ARENA_DIAMETER))
"""DeepLTL's lidars read exp(−0.5 d); its wall sensor exp(−d) of the distance to each bound."""
_LIDAR_BLOCKS = tuple((12 + 16 * k, 28 + 16 * k) for k in range(4))
"""Each colour's 16-bin lidar, in proposition order (`ltlx.envs.zones.sensors.observation`)."""
_DEEPLTL_COLOURS = ("blue", "green", "magenta", "yellow")
_MINIGRID_PROPS = tuple(
    sorted(
        [
            "facing_green_door",
            "facing_green_key",
            "facing_red_door",
            "facing_red_key",
            "facing_wall",
            "green_door_unlocked",
            "holding_green_key",
            "holding_red_key",
            "red_door_unlocked",
        ]
    )
)
_MINIGRID_ROLE_BLOCKS = tuple((147 + 52 * k, 147 + 52 * (k + 1)) for k in range(len(_MINIGRID_PROPS)))
"""MiniGrid's `roles` observation: the 7×7×3 symbolic view (147 values), then per proposition a
7×7 map and three relation bits (`ltlx.envs.minigrid.views`)."""
_TOY_PROPS = ("a", "b", "c")

# The point robot's thrust command saturates at |a0| = 0.05 (MuJoCo clamps the motor's force to
# ±0.05 before its gear); its yaw command is a velocity servo's target over the whole range.
_POINT_ROBOT_ACTION_SPANS = (0.05, 1.0)

ENVS: Mapping[str, EnvInfo] = MappingProxyType(
    {
        info.name: info
        for info in (
            EnvInfo(
                name="zones",
                gym_id="ltlx/Zones-v0",
                propositions=_ZONE_COLOURS,
                aliases=_lower_case_aliases(_ZONE_COLOURS),
                description="ZoneEnv (LTL2Action / GCRL-LTL): point robot, 8 zones, two each of J, W, R, Y.",
                input_scale=_ZONE_INPUT_SCALE,
                distance_inputs=_ZONE_DISTANCE_INPUTS,
                proposition_inputs=_LIDAR_BLOCKS,
                exclusive=(_ZONE_COLOURS,),
                action_spans=_POINT_ROBOT_ACTION_SPANS,
            ),
            EnvInfo(
                name="zones-deepltl",
                gym_id="ltlx/ZonesDeepLTL-v0",
                propositions=_DEEPLTL_COLOURS,
                description="DeepLTL's ZoneEnv variant: green/yellow/blue/magenta zones, radius 0.4.",
                input_scale=_ZONE_INPUT_SCALE,
                distance_inputs=_DEEPLTL_DISTANCE_INPUTS,
                proposition_inputs=_LIDAR_BLOCKS,
                exclusive=(_DEEPLTL_COLOURS,),
                action_spans=_POINT_ROBOT_ACTION_SPANS,
            ),
            EnvInfo(
                name="minigrid",
                gym_id="ltlx/MiniGrid-TwoKeysTwoDoors-v0",
                propositions=_MINIGRID_PROPS,
                description="MiniGrid two keys, two locked doors; the paper's sparse-reward task (§4.2).",
                proposition_inputs_by_observation=MappingProxyType({"roles": _MINIGRID_ROLE_BLOCKS}),
            ),
            EnvInfo(
                name="toy",
                gym_id="ltlx/Toy-v0",
                propositions=_TOY_PROPS,
                description="A tiny grid with three propositions and discrete moves, for tests that train in seconds.",
            ),
            EnvInfo(
                name="toy-continuous",
                gym_id="ltlx/ToyContinuous-v0",
                propositions=_TOY_PROPS,
                description="The toy grid with continuous velocity actions in Box(-1, 1, (2,)), a tiny ZoneEnv.",
            ),
        )
    }
)


def env_info(name: str) -> EnvInfo:
    """Look an environment up by short name or gymnasium id; KeyError names the valid choices."""
    if name in ENVS:
        return ENVS[name]
    for info in ENVS.values():
        if info.gym_id == name:
            return info
    raise KeyError(f"unknown environment {name!r}; known: {', '.join(sorted(ENVS))}")
