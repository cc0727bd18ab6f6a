"""Layouts: where the robot starts, which way it faces, and where the zones are.

Sampling follows safety-gym's placement rules (spec §2.3): the robot is placed first, then the
zones; every object is drawn uniformly from the placement square shrunk by its own keepout, and a
draw is rejected if it is closer to an already placed object than the sum of the two keepouts
(plus a margin of 0). Each object gets 100 tries, after which the whole layout is redrawn, up to
10 000 times. The start yaw is uniform in [0, 2π). The fixed walls carry no keepout of their own
in ZoneEnv, so they never reject a draw; the shrunken square already keeps objects inside them.

Unlike LTL2Action, which draws layouts from OS entropy and ignores its seed (spec §2.5), the only
source of randomness here is the `numpy.random.Generator` passed in, so `reset(seed=k)` always
yields the same layout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlx.envs.catalog import ENVS
from ltlx.envs.zones.params import ZoneParams


class ResamplingError(RuntimeError):
    """No valid layout was found within the documented number of attempts."""


@dataclass(frozen=True, slots=True)
class Layout:
    """One episode's initial configuration. Positions in metres (world frame), yaw in radians."""

    robot_pos: tuple[float, float]
    robot_yaw: float
    zones: Mapping[str, tuple[tuple[float, float], ...]]
    """Zone centres per proposition, `zones_per_colour` each."""

    def as_dict(self) -> dict[str, Any]:
        """The plain-data form accepted by `reset(options=...)` (lists, so it round-trips through YAML/JSON)."""
        return {
            "robot_pos": [float(v) for v in self.robot_pos],
            "robot_yaw": float(self.robot_yaw),
            "zones": {p: [[float(x), float(y)] for x, y in c] for p, c in self.zones.items()},
        }

    def zone_array(self, propositions: tuple[str, ...]) -> np.ndarray:
        """Zone centres as a (n_zones, 2) array, in label order (propositions sorted, then index)."""
        return np.array([c for p in propositions for c in self.zones[p]], dtype=np.float64)


def _as_point(value: Any, what: str) -> tuple[float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be a finite [x, y] pair, got {value!r}")
    return float(arr[0]), float(arr[1])


def _fixed_parts(
    options: Mapping[str, Any], params: ZoneParams
) -> tuple[tuple[float, float] | None, float | None, dict[str, tuple[tuple[float, float], ...]]]:
    """Validate the user-placed parts of a layout (robot_pos, robot_yaw, zones per colour)."""
    unknown = set(options) - {"robot_pos", "robot_yaw", "zones"}
    if unknown:
        raise ValueError(f"unknown layout keys {sorted(unknown)}; expected robot_pos, robot_yaw, zones")
    robot = _as_point(options["robot_pos"], "robot_pos") if "robot_pos" in options else None
    yaw = None
    if "robot_yaw" in options:
        yaw = float(options["robot_yaw"])
        if not math.isfinite(yaw):
            raise ValueError(f"robot_yaw must be finite, got {options['robot_yaw']!r}")
    zones: dict[str, tuple[tuple[float, float], ...]] = {}
    for name, centres in dict(options.get("zones") or {}).items():
        prop = ENVS[params.env_name].canonical(name)  # accepts the catalog's aliases (j for J, ...)
        if prop is None:
            raise ValueError(f"unknown zone colour {name!r}; this variant has {params.propositions}")
        pts = tuple(_as_point(c, f"zones[{prop!r}][{i}]") for i, c in enumerate(centres))
        if len(pts) != params.zones_per_colour:
            raise ValueError(f"zones[{prop!r}] needs {params.zones_per_colour} centres, got {len(pts)}")
        zones[prop] = pts
    return robot, yaw, zones


def sample_layout(
    rng: np.random.Generator, params: ZoneParams, fixed: Mapping[str, Any] | None = None
) -> Layout:
    """Draw a layout with safety-gym's rejection rules; parts given in `fixed` are kept as they are.

    Fixed parts count as already placed, so sampled objects keep their keepout from them; they are
    not checked against each other (placing things exactly is the caller's decision).
    """
    robot_fixed, yaw_fixed, zones_fixed = _fixed_parts(fixed or {}, params)
    # Objects to place, in safety-gym's order: robot, then zones (colour order, then index).
    todo: list[tuple[str, float]] = []
    if robot_fixed is None:
        todo.append(("robot", params.robot_keepout))
    for prop in params.propositions:
        if prop not in zones_fixed:
            todo += [(prop, params.zone_keepout)] * params.zones_per_colour
    base: list[tuple[float, float, float]] = []  # (x, y, keepout) of fixed objects
    if robot_fixed is not None:
        base.append((*robot_fixed, params.robot_keepout))
    base += [(x, y, params.zone_keepout) for pts in zones_fixed.values() for x, y in pts]

    for _ in range(params.layout_resamples):
        placed = list(base)
        drawn: list[tuple[str, float, float]] = []
        for name, keepout in todo:
            lim = params.placement_extent - keepout
            for _ in range(params.retries_per_object):
                x, y = rng.uniform(-lim, lim, size=2)
                if all(
                    math.hypot(x - px, y - py) >= keepout + pk + params.placement_margin for px, py, pk in placed
                ):
                    break
            else:
                break  # this object did not fit: redraw the whole layout
            placed.append((float(x), float(y), keepout))
            drawn.append((name, float(x), float(y)))
        else:
            yaw = yaw_fixed if yaw_fixed is not None else float(rng.uniform(0.0, 2.0 * math.pi))
            robot = robot_fixed
            zones = {p: list(c) for p, c in zones_fixed.items()}
            for name, x, y in drawn:
                if name == "robot":
                    robot = (x, y)
                else:
                    zones.setdefault(name, []).append((x, y))
            assert robot is not None
            return Layout(
                robot_pos=robot,
                robot_yaw=yaw,
                zones={p: tuple(zones[p]) for p in params.propositions},
            )
    raise ResamplingError(f"no valid ZoneEnv layout after {params.layout_resamples} attempts")


LINE_CLEARANCE = 0.2
"""m: how close to a zone's centre a straight drive passes for the zone to be "on the line" (a
zone's radius is 0.25 m, so such a drive enters it)."""
LINE_SPAN = (0.2, 0.8)
"""The part of the way, as fractions of the line from start to target, in which the zone must lie:
not at the start (the robot would already be leaving it) nor at the target (it would overlap it)."""


def zone_on_the_line(start: np.ndarray, target: np.ndarray, centres: np.ndarray) -> bool:
    """Whether the straight line from `start` to `target` runs through one of the zones centred at
    `centres` ((n, 2), any frame shared with the two points): within LINE_CLEARANCE of a centre,
    LINE_SPAN of the way along. Driving straight at `target` then enters that zone, and keeping
    out of it takes a detour: the geometry of the `blocked` suite."""
    start, target = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
    line = target - start
    length2 = float(np.dot(line, line))
    if length2 == 0.0:
        return False
    for centre in np.asarray(centres, dtype=float).reshape(-1, 2):
        along = float(np.dot(centre - start, line)) / length2
        off = float(np.linalg.norm(start + along * line - centre))
        if LINE_SPAN[0] <= along <= LINE_SPAN[1] and off <= LINE_CLEARANCE:
            return True
    return False
