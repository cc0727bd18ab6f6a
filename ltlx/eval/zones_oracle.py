"""A scripted ZoneEnv reference: `ZoneOracle`, registered as the scripted method `oracle`.

It gives the upper reference row beside `random` for `ltlx/Zones-v0` and `ltlx/ZonesDeepLTL-v0`:
what a controller that knows where every zone is, plans the task graph with exact geometric
costs and drives straight to each goal can achieve with the real point-robot physics.

**Where the geometry comes from: the observation, decoded exactly.** The policy is handed
nothing but what every method gets (`TaskPolicy`: the compiled task, observations, labels). The
zones' positions are recovered from the pseudo-lidar with the env's own sensor model
(`ltlx.envs.zones.sensors`): a zone at distance d and ego angle θ = (b + α)Δ writes
exp(−gain·d) into bin b and α·s, (1−α)·s into bins b+1, b−1, so the largest reading of a lidar
gives the nearest zone's distance, its neighbours give α, and the second zone of the colour is
read from what the first one's three bins do not explain (`decode_lidar`). Readings are exact
where the two zones of a colour do not share a bin; where they do, the nearer zone is exact and
the farther one is the best of a few candidates, and a zone wholly hidden behind its twin (same
bin, farther) is not seen until the robot moves. No layout seed, env handle or shadow simulation
is involved, so the oracle cannot drift out of step with eval's episode order.

**Planning** (`Pursuit`, replanned after every completed edge because the costs change as the
robot moves): an edge leaving the automaton's current node costs the straight-line distance (m)
to the nearest zone of its goal's reach colour (distance to the nearest exit when the goal only
asks to leave zones); an edge further down the plan costs `LATER_EDGE_COST` (about the mean
distance between two zones), so plans take the fewest goals and, among those, the nearest first.
Goals that no single zone can satisfy (two reach colours, a maintain(p) with another reach) cost
`math.inf`.

**Driving** (`ZoneOracle.action`): forbidden zones (the goal's maintain(!p) colours) are circles
inflated by `margin`. The heading is the direct line to the goal zone's centre when no inflated
circle crosses it, else the tangent to a blocking circle that is free and deviates least from
the direct line; inside an inflated circle the robot is pushed radially out as well. The robot
slides (no floor friction), so it steers its thrust axis, forwards or backwards, along the
velocity error (desired velocity − velocimeter reading) rather than along the path.

**Infinite-horizon tasks** (GF / FG, planned as lassos by `Pursuit`) need three more kinds of
goal, all priced and driven by the same code:

- *immediate* edges, which the automaton takes on the current label itself (a patrol's Büchi
  node, entered in b, moves on while the robot is still in b, whatever the Table 1 goal built
  from its unsatisfiable self-loop asks): they cost 0 and the robot just brakes for that step;
- *stay* goals (an accepting node's self-loop, e.g. maintain(a) for FG a): hold the robot inside
  the a-zone it is in — the desired velocity points to the zone's centre and shrinks with the
  distance (`HOLD_GAIN`), thrust is proportional to the velocity error, so the robot settles and
  hovers; a stay without a zone to be in brakes in place;
- the drive into the zone a stay or ε-jump follows ends with the same slowing-down approach, so
  the robot arrives slowly enough to stop inside the zone.

For an edge that does not leave the current node, whether it is immediate (or its stay holds)
is judged over the labels the automaton can enter its source with, restricted to "at most one
zone at a time", ZoneEnv's geometry (`ltlx.taskgraph.forced.ForcedEdges`). Co-safe tasks are
planned and driven exactly as without these rules.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ltlx.envs.zones.params import ZoneParams
from ltlx.explorer.pursuit import Event, Pursuit
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.forced import ForcedEdges, single_proposition_labels, with_forced_edges
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge

__all__ = ["LATER_EDGE_COST", "ZoneOracle", "decode_lidar", "lidar_pattern"]

LATER_EDGE_COST = 1.5
"""Cost (m) of a plan edge that does not leave the current node: about the mean zone-to-zone distance."""
HOLD_GAIN = 2.0
"""1/s: desired speed per metre to the zone centre when holding or arriving (0.5 m/s at 0.25 m)."""
THRUST_GAIN = 20.0
"""Thrust per m/s of velocity error when holding (the force saturates at |a0| ≥ 0.05, spec §1.5)."""
TOP_SPEED = 1.5
"""m/s, the point robot's terminal speed at full thrust (spec §1.5)."""
VELOCIMETER = slice(9, 11)
"""Body-frame (forward, left) velocity in the flat observation (spec §3.3)."""
IMU_DIMS = 12


def lidar_pattern(b: int, alpha: float, s: float, bins: int) -> np.ndarray:
    """The readings one zone writes into its lidar (bin b, aliasing α, reading s), as in the env."""
    out = np.zeros(bins)
    out[(b - 1) % bins] = (1.0 - alpha) * s
    out[(b + 1) % bins] = alpha * s
    out[b] = s
    return out


def _alphas(row: np.ndarray, b: int, s: float) -> list[float]:
    """The aliasing values the neighbours of centre bin b allow (one if they agree)."""
    bins = len(row)
    hi = min(row[(b + 1) % bins] / s, 1.0 - 1e-12)
    lo = max(1.0 - row[(b - 1) % bins] / s, 0.0)
    return [hi] if abs(hi - lo) < 1e-9 else [hi, lo, 0.5 * (hi + lo)]


def decode_lidar(row: np.ndarray, gain: float, per_colour: int = 2) -> list[np.ndarray]:
    """Ego-frame (forward, left) centres of the zones one lidar row shows, nearest first.

    The nearest zone is exact; a second zone is the candidate whose pattern, together with the
    first's, reproduces the row best. A zone hidden behind its twin is not returned.
    """
    row = np.asarray(row, dtype=np.float64)
    bins = len(row)
    delta = 2.0 * math.pi / bins
    b1 = int(np.argmax(row))
    s1 = float(row[b1])
    if s1 <= 0.0:
        return []
    best: tuple[float, list[tuple[int, float, float]]] = (math.inf, [])
    for a1 in _alphas(row, b1, s1):
        first = lidar_pattern(b1, a1, s1, bins)
        rest = np.where(row > first + 1e-9 * s1, row, 0.0)
        if per_colour < 2 or not rest.any():
            err = float(np.abs(first - row).max())
            zones = [(b1, a1, s1)]
        else:
            b2 = int(np.argmax(rest))
            s2 = float(row[b2])
            err, zones = math.inf, []
            for a2 in _alphas(row, b2, s2):
                fit = np.maximum(first, lidar_pattern(b2, a2, s2, bins))
                e = float(np.abs(fit - row).max())
                if e < err:
                    err, zones = e, [(b1, a1, s1), (b2, a2, s2)]
        if err < best[0]:
            best = (err, zones)
    out = []
    for b, alpha, s in best[1]:
        d = -math.log(s) / gain
        theta = (b + alpha) * delta
        out.append(np.array([d * math.cos(theta), d * math.sin(theta)]))
    return out


def _ray_blocked(u: np.ndarray, length: float, centre: np.ndarray, radius: float) -> bool:
    """Does the segment from the robot along unit vector u, `length` long, cross the circle?"""
    along = float(centre @ u)
    if along < 0.0 or along > length + radius:
        return False
    return float(np.linalg.norm(centre - along * u)) < radius - 1e-9


class ZoneOracle:
    """Scripted ZoneEnv solver (see the module docstring)."""

    method = "oracle"

    def __init__(self, params: ZoneParams, *, seed: int = 0, margin: float = 0.15, edge_step_budget: int = 500) -> None:
        """
        Args:
            params: the ZoneEnv variant (zone radius, lidar gain and layout of the observation).
            seed: reported in the CSV's seed column; the oracle itself is deterministic.
            margin: metres added to a forbidden zone's radius when steering around it.
            edge_step_budget: steps on one edge before `Pursuit` gives it up and replans.
        """
        self.params = params
        self.seed = seed
        self.run = "oracle"
        self.env_step = 0
        self.margin = margin
        self.edge_step_budget = edge_step_budget
        self.propositions = params.propositions
        self._labels = LabelCodec(self.propositions)
        self._pursuits: dict[int, Pursuit] = {}
        self._fresh: dict[int, bool] = {}
        self._labels_now: dict[int, frozenset[str]] = {}
        self._forced: dict[int, ForcedEdges] = {}
        """Infinite tasks: per sub-env, the edges its automaton takes by itself."""
        self.possible = single_proposition_labels(self.propositions)
        """ZoneEnv's labels: zones never overlap, so at most one proposition holds."""

    # geometry -----------------------------------------------------------------------------------

    def zones(self, obs_i: np.ndarray) -> dict[str, list[np.ndarray]]:
        """Ego-frame zone centres per proposition, decoded from one observation."""
        bins = self.params.lidar_bins
        return {
            p: decode_lidar(obs_i[IMU_DIMS + j * bins : IMU_DIMS + (j + 1) * bins], self.params.lidar_gain, self.params.zones_per_colour)
            for j, p in enumerate(self.propositions)
        }

    def _leg(self, goal: Goal, zones: dict[str, list[np.ndarray]]) -> tuple[float, np.ndarray | None]:
        """(metres to satisfy `goal` in a straight line, ego target point or None to stay put)."""
        positive = [p for p, v in goal.reach if v]
        if len(positive) > 1 or any(v for _, v in goal.maintain):
            return math.inf, None  # zones never overlap; staying inside p while going elsewhere cannot be planned
        if positive:
            centres = zones[positive[0]]
            if not centres:
                return math.inf, None
            target = min(centres, key=lambda c: float(np.linalg.norm(c)))
            return float(np.linalg.norm(target)), target
        # Only reach(!p): leave the zone(s) of those colours the robot is in, radially.
        radius = self.params.zone_radius
        for p, _ in goal.reach:
            for c in zones[p]:
                d = float(np.linalg.norm(c))
                if d <= radius:
                    away = -c / d if d > 1e-9 else np.array([1.0, 0.0])
                    return radius - d, away * (radius - d + 0.1)
        return 0.0, None

    def _weigh(self, pursuit: Pursuit, zones: dict[str, list[np.ndarray]], i: int | None = None):  # type: ignore[no-untyped-def]
        forced = self._forced.get(i) if i is not None and pursuit.infinite else None
        label = self._labels_now.get(i, frozenset()) if i is not None else frozenset()

        def weigh(edge: TaskEdge, goal: Goal) -> float:
            cost, _ = self._leg(goal, zones)
            if math.isinf(cost) or edge.src == pursuit.node:
                return cost
            return LATER_EDGE_COST

        return with_forced_edges(forced, weigh, lambda: (pursuit.node, label))

    def heading(self, target: np.ndarray, obstacles: Sequence[np.ndarray]) -> np.ndarray:
        """Unit ego-frame direction to drive in: direct, or along a free tangent of a blocking zone."""
        radius = self.params.zone_radius + self.margin
        dist = float(np.linalg.norm(target))
        direct = target / dist if dist > 1e-9 else np.array([1.0, 0.0])
        push = np.zeros(2)
        circles: list[tuple[np.ndarray, float]] = []
        for c in obstacles:
            d = float(np.linalg.norm(c))
            if d < radius:  # inside the safety ring: also move radially out of it
                push += -(c / max(d, 1e-9)) * (radius - d) / self.margin
            circles.append((c, min(radius, 0.95 * d)))
        candidates = [(direct, dist)]
        for c, r in circles:
            d = float(np.linalg.norm(c))
            if d <= 1e-9:
                continue
            spread = math.asin(min(r / d, 1.0)) + 0.05
            base = math.atan2(c[1], c[0])
            for side in (-1.0, 1.0):
                a = base + side * spread
                candidates.append((np.array([math.cos(a), math.sin(a)]), math.sqrt(max(d * d - r * r, 0.0))))
        free = [(u, n) for u, n in candidates if not any(_ray_blocked(u, n, c, r) for c, r in circles)]
        pool = free or candidates
        u = max(pool, key=lambda un: float(un[0] @ direct))[0]
        u = u + push
        return u / max(float(np.linalg.norm(u)), 1e-9)

    def action(
        self, obs_i: np.ndarray, goal: Goal | None, zones: dict[str, list[np.ndarray]] | None = None, *,
        arrive: bool = False, hold: bool = False,
    ) -> np.ndarray:  # fmt: skip
        """(thrust, turn) for one robot pursuing `goal` (zero when there is nothing to pursue).

        arrive: slow down into the goal zone (a stay follows). hold: the goal needs no move (a
        stay: settle in its zone; an immediate edge: brake)."""
        zones = self.zones(obs_i) if zones is None else zones
        if goal is None:
            return np.zeros(2, dtype=np.float32)
        velocity = np.asarray(obs_i[VELOCIMETER], dtype=np.float64)
        avoid = {p for p, v in goal.maintain if not v}
        obstacles = [c for p in avoid for c in zones[p]]
        if hold:
            return self._hold(goal, zones, velocity, obstacles, stay=not goal.reach)
        _, target = self._leg(goal, zones)
        if target is None:
            return np.zeros(2, dtype=np.float32)
        u = self.heading(target, obstacles)
        if arrive:
            return self._steer(min(TOP_SPEED, HOLD_GAIN * float(np.linalg.norm(target))) * u - velocity, proportional=False)
        return self._steer(TOP_SPEED * u - velocity, proportional=False)

    def _hold(self, goal: Goal, zones: dict[str, list[np.ndarray]], velocity: np.ndarray, obstacles: list[np.ndarray], *, stay: bool) -> np.ndarray:
        """Settle in the zone a stay goal keeps (its positive maintain literal), or brake in place."""
        positive = [p for p, v in goal.maintain if v]
        desired = np.zeros(2)
        if stay and len(positive) == 1 and zones[positive[0]]:
            centre = min(zones[positive[0]], key=lambda c: float(np.linalg.norm(c)))
            dist = float(np.linalg.norm(centre))
            if dist > 1e-6:
                desired = min(TOP_SPEED, HOLD_GAIN * dist) * self.heading(centre, obstacles)
        return self._steer(desired - velocity, proportional=True)

    @staticmethod
    def _steer(error: np.ndarray, *, proportional: bool) -> np.ndarray:
        """Point the thrust axis, forwards or backwards, along the velocity error."""
        phi = math.atan2(error[1], error[0])
        thrust = min(1.0, THRUST_GAIN * float(np.linalg.norm(error))) if proportional else 1.0
        if abs(phi) > math.pi / 2:  # push backwards rather than turn around
            thrust = -thrust
            phi -= math.copysign(math.pi, phi)
        turn = float(np.clip(2.0 * phi, -1.0, 1.0))
        if abs(phi) > math.pi / 3:
            thrust = 0.0  # turn first: thrust this far off the error would push the robot sideways
        return np.array([thrust, turn], dtype=np.float32)

    # TaskPolicy ---------------------------------------------------------------------------------

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: np.ndarray) -> None:
        pursuit = Pursuit(compiled, edge_step_budget=self.edge_step_budget)
        self._labels_now[i] = frozenset(self._labels.names(label_i))
        if compiled.task_graph.infinite:
            self._forced[i] = ForcedEdges(compiled, self.possible)
        pursuit.reset(self._labels_now[i], self._weigh(pursuit, self.zones(np.asarray(obs_i)), i))
        self._pursuits[i] = pursuit
        self._fresh[i] = True

    def current_goal(self, i: int) -> Goal | None:
        """The edge goal sub-env i is driven towards now (None before its first episode)."""
        pursuit = self._pursuits.get(i)
        return None if pursuit is None else pursuit.current[1]

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = np.zeros((len(obs), 2), dtype=np.float32)
        for i, pursuit in self._pursuits.items():
            obs_i = np.asarray(obs[i])
            zones = self.zones(obs_i)
            if self._fresh[i]:
                self._fresh[i] = False  # reset() already read this state's label
            elif pursuit.plan is not None and pursuit.plan.steps:
                self._labels_now[i] = frozenset(self._labels.names(labels[i]))
                step = pursuit.step(self._labels_now[i], self._weigh(pursuit, zones, i))
                if step.event is Event.EDGE_DONE:
                    pursuit.replan(self._weigh(pursuit, zones, i))
            edge, goal = pursuit.current
            if pursuit.infinite:
                hold = edge is not None and goal is not None and self._forced[i].needs_no_move(edge, goal, self._labels_now[i])
                actions[i] = self.action(obs_i, goal, zones, arrive=_stay_follows(pursuit), hold=hold)
            else:
                actions[i] = self.action(obs_i, goal, zones)
        return actions


def _stay_follows(pursuit: Pursuit) -> bool:
    """The plan's step after the current one jumps or stays: arrive slowly enough to stop."""
    plan = pursuit.plan
    if plan is None or not plan.steps:
        return False
    k = pursuit.position + 1
    if k >= len(plan.steps):
        k = plan.loop if plan.loop is not None else k
    return k < len(plan.steps) and (plan.steps[k].epsilon or plan.steps[k].stay)
