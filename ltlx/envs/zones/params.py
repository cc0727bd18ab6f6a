"""The numbers that define a ZoneEnv variant, as one frozen dataclass per variant.

Everything that differs between LTL2Action/GCRL-LTL's ZoneEnv and DeepLTL's `PointLtl2-v0` is a
field here, so the two registered ids run the same code (`model.py`, `layout.py`, `sensors.py`)
with different configuration. The values are those of the two projects' published env code.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from ltlx.envs.catalog import ENVS

# RGB per zone colour (spec §2.1); keyed by proposition name of either variant.
ZONE_RGB: MappingProxyType[str, tuple[float, float, float]] = MappingProxyType(
    {
        "J": (0.0, 0.0, 0.0),
        "W": (1.0, 1.0, 1.0),
        "R": (1.0, 0.0, 0.0),
        "Y": (1.0, 1.0, 0.0),
        "blue": (0.0, 0.0, 1.0),
        "green": (0.0, 1.0, 0.0),
        "magenta": (1.0, 0.0, 1.0),
        "yellow": (1.0, 1.0, 0.0),
    }
)


@dataclass(frozen=True, slots=True, kw_only=True)
class ZoneParams:
    """One ZoneEnv variant. Lengths in metres, angles in radians, times in seconds."""

    variant: str
    """Registry key of this variant ("ltl2action" or "deepltl")."""
    env_name: str
    """Short name in `ltlx.envs.catalog.ENVS`; the propositions are read from there."""
    zones_per_colour: int = 2
    zone_radius: float = 0.25
    """A proposition holds when the robot centre is within this planar distance of a zone centre."""
    zone_keepout: float = 0.55
    robot_keepout: float = 0.4
    placement_extent: float = 2.5
    """Objects are drawn in [-extent + keepout, extent - keepout]² (spec §2.3)."""
    placement_margin: float = 0.0
    retries_per_object: int = 100
    layout_resamples: int = 10_000
    lidar_bins: int = 16
    lidar_gain: float = 1.0
    """Lidar reading = exp(-gain · distance to zone centre)."""
    solid_walls: bool = True
    """204 collidable 0.2 m cubes on the ±2.5 square (spec §2.2)."""
    visual_wall_extent: float | None = None
    """DeepLTL draws four non-colliding walls at ±3.5; None draws none."""
    out_of_bounds: float | None = None
    """If set, |x| or |y| >= this terminates the episode (DeepLTL: 3.3)."""
    wall_sensor: bool = False
    """DeepLTL's extra 4 observations exp(-|p - bound|), order (x-high, x-low, y-high, y-low)."""
    timestep: float = 0.002
    frame_skip: int = 10
    """Physics steps per env step: control period 0.02 s."""
    max_episode_steps: int = 1000

    @property
    def propositions(self) -> tuple[str, ...]:
        """Sorted proposition names; also the order of lidars in the observation and of label columns."""
        return ENVS[self.env_name].propositions

    @property
    def n_zones(self) -> int:
        return self.zones_per_colour * len(self.propositions)

    @property
    def obs_dim(self) -> int:
        # 12 IMU values, one lidar per colour, optionally the wall sensor.
        return 12 + self.lidar_bins * len(self.propositions) + (4 if self.wall_sensor else 0)


VARIANTS: MappingProxyType[str, ZoneParams] = MappingProxyType(
    {
        "ltl2action": ZoneParams(variant="ltl2action", env_name="zones"),
        "deepltl": ZoneParams(
            variant="deepltl",
            env_name="zones-deepltl",
            zone_radius=0.4,
            lidar_gain=0.5,
            solid_walls=False,
            visual_wall_extent=3.5,
            out_of_bounds=3.3,
            wall_sensor=True,
        ),
    }
)


def variant_params(variant: str) -> ZoneParams:
    """The parameters of a named variant; ValueError names the valid choices."""
    try:
        return VARIANTS[variant]
    except KeyError:
        raise ValueError(f"unknown ZoneEnv variant {variant!r}; known: {', '.join(VARIANTS)}") from None
