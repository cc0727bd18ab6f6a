"""How fast a policy drives on ZoneEnv: every leg it pursues, how far its zone was, how long it took.

    python3 benchmarks/zone_legs.py --run RUN --suite infinite --episodes 3 --out legs_ltlx.csv
    python3 benchmarks/zone_legs.py --method oracle --suite infinite --episodes 3 --out legs_oracle.csv
    python3 benchmarks/zone_legs.py --replay RUN [--after STEP] [--before STEP] --out legs_training.csv
    python3 benchmarks/zone_legs.py --summarise legs_ltlx.csv legs_oracle.csv [--by-task] [--out summary.md]
    python3 benchmarks/zone_legs.py --chance 2000

Runs `ltlx eval`'s protocol (`evaluate_suite`, the same layouts) with the policy wrapped so that
every step it reads the goal the policy pursues (`current_goal(i)`: a trained ltlx run, or the
scripted oracle) and the robot's true position. A *leg* is a maximal run of steps on one goal
whose reach part names exactly one zone colour X (reach(X & !w) ∧ maintain(!j), say; exits and
stays are not legs): one CSV row with the distance from where it began to the edge of the nearest
X zone, its steps, whether X was entered, the path driven and the mean speed. A timed-out edge
that is retried with the same goal stays one leg.

`--replay` reads the legs a run practised instead: every goal segment in its checkpoint's replay
that asks for one zone, its start distance decoded from the lidar of its first observation (the
env's sensor model, as the oracle decodes it), and whether the zone was entered before the
segment ended (exploration noise included).

The summary compares methods on the legs that began at least 0.5 m from their zone: how many
were entered, steps per metre of the entered ones (the oracle drives at the robot's top speed,
1.5 m/s = 33 steps per metre, less its start from rest), and the legs that ended without entering
their zone after 300 steps or more (an edge's budget in the `zones` experiments) or were parked
(mean speed under 0.2 m/s over 50 steps or more); a second table splits the legs entered by
their start distance. A third takes the legs whose goal forbids a zone (maintain(!c)) and splits
them by whether a forbidden zone lay on the straight line to the target when the leg began (the
`blocked` suite's geometry): how often each kind was practised or driven, how often it reached
its zone and how often it entered a forbidden one. Read on a run's replay, it says whether
training practised reaching past a forbidden zone at all. `--chance N` gives the rate chance
offers: over N layouts of the faithful env (seeds 0..N−1, the robot where it starts), each with
one forbidden colour and one target colour drawn at random (`random.Random(0)`), the share whose
line to the nearest target zone runs through a forbidden zone. `--by-task` adds a table per
method and task, over all its legs: the median start distance, the median steps and detour
(path over start distance, legs from 0.5 m or more) of the entered legs, and the steps spent on legs never entered.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ltlx.config.registry import load_registry
from ltlx.config.schema import TaskSuite
from ltlx.envs.vector import make_vector_env
from ltlx.envs.zones.layout import zone_on_the_line
from ltlx.envs.zones.vector import ZoneVectorEnv
from ltlx.eval.evaluate import compile_suite, evaluate_suite
from ltlx.eval.loaders import PolicyLoadError, load_run_policy, scripted_policy
from ltlx.files import atomic_path, read_csv_rows, write_csv_atomic
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import Goal, GoalSpace

COLUMNS = ("method", "suite", "task", "episode", "leg", "goal", "zone", "start_distance", "steps", "entered", "path", "speed")
CONSTRAINT_COLUMNS = ("forbidden", "blocked", "violated")
"""Appended to COLUMNS (leg CSVs written without them still read): the zone colours the leg's goal
forbids (maintain(!c)), whether one of their zones lay on the straight line to the nearest zone
of the leg's colour when it began (`zone_on_the_line`, the `blocked` suite's geometry), and
whether the robot entered a forbidden zone during the leg; all three empty for a leg that forbids
no zone."""
STEPS_PER_SECOND = 50.0
"""ZoneEnv's control rate (20 ms per env step)."""
MIN_DISTANCE = 0.5
LONG_LEG = 300
PARKED_SPEED, PARKED_STEPS = 0.2, 50


def forbidden_of(goal: Goal, colours: frozenset[str]) -> tuple[str, ...]:
    """The zone colours `goal` asks to keep out of (its maintain(!c) literals), in label order."""
    return tuple(sorted(p for p, v in goal.maintain if not v and p in colours))


def blocked_at_start(start: np.ndarray, zones: dict[str, Any], zone: str, forbidden: tuple[str, ...]) -> bool:
    """Whether a zone of a `forbidden` colour lies on the straight line from `start` to the nearest
    `zone` zone (positions in one frame: the world's, or the robot's with `start` at the origin)."""
    centres = np.asarray(zones[zone], dtype=float).reshape(-1, 2)
    target = centres[int(np.argmin(np.linalg.norm(centres - start, axis=1)))]
    return any(zone_on_the_line(start, target, np.asarray(zones[c], dtype=float)) for c in forbidden if len(zones[c]))


def constraint_cells(forbidden: tuple[str, ...], blocked: bool, violated: bool) -> dict[str, Any]:
    """The CONSTRAINT_COLUMNS of one leg."""
    if not forbidden:
        return {"forbidden": "", "blocked": "", "violated": ""}
    return {"forbidden": " ".join(forbidden), "blocked": int(blocked), "violated": int(violated)}


def zone_of(goal: Goal | None, colours: frozenset[str]) -> str | None:
    """The one zone colour `goal` asks to reach (None for exits, stays and several colours)."""
    if goal is None:
        return None
    wanted = [p for p, v in goal.reach if v and p in colours]
    return wanted[0] if len(wanted) == 1 else None


@dataclass
class _Leg:
    episode: int
    index: int
    goal: Goal
    zone: str
    start_distance: float
    last: np.ndarray
    steps: int = 0
    path: float = 0.0
    entered: bool = False
    forbidden: tuple[str, ...] = ()
    blocked: bool = False
    violated: bool = False


class _Watched:
    """The evaluation's vector env, reporting every step's true positions and labels to `on_step`."""

    def __init__(self, env: ZoneVectorEnv, on_step: Any) -> None:
        self._env, self._on_step = env, on_step
        self._codec = LabelCodec(env.propositions)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._env, name)

    def step(self, actions: np.ndarray) -> Any:
        out = self._env.step(actions)
        info = out[4]
        self._on_step(self._env.robot_pos, self._codec.matrix(info["label"], self._env.num_envs, present=info.get("_label")))
        return out


@dataclass
class LegRecorder:
    """A TaskPolicy that forwards to `policy` and writes one row per leg (module docstring).

    The legs are followed in the env's own steps (`watch`), so the step that ends an episode
    counts; `episode_ended` (evaluate's on_row) closes the sub-env's leg when its episode is scored."""

    policy: Any
    env: ZoneVectorEnv
    radius: float
    rows: list[dict[str, Any]] = field(default_factory=list)
    _open: dict[int, _Leg] = field(default_factory=dict)
    _goal: dict[int, Goal | None] = field(default_factory=dict)
    _episode: dict[int, int] = field(default_factory=dict)
    _task: dict[int, str] = field(default_factory=dict)
    _steps: dict[int, int] = field(default_factory=dict)
    _legs: dict[int, int] = field(default_factory=dict)
    _running: set[int] = field(default_factory=set)
    _started: int = 0
    formulas: dict[str, str] = field(default_factory=dict)
    """Task name -> formula, of the suite being driven (as `reset` receives it compiled)."""

    def __post_init__(self) -> None:
        self.method, self.run, self.seed, self.env_step = self.policy.method, self.policy.run, self.policy.seed, self.policy.env_step
        if not callable(getattr(self.policy, "current_goal", None)):
            raise PolicyLoadError(f"method {self.policy.method!r} pursues no goals to time (a trained ltlx run or the oracle)")
        self.propositions: tuple[str, ...] = tuple(self.env.propositions)
        self._colours = frozenset(self.propositions)

    def watch(self) -> _Watched:
        return _Watched(self.env, self._stepped)

    def seed_eval(self, seed: int) -> None:
        if hasattr(self.policy, "seed_eval"):
            self.policy.seed_eval(seed)

    def reset(self, i: int, compiled: Any, obs_i: np.ndarray, label_i: Any) -> None:
        self._close(i)
        self.policy.reset(i, compiled, obs_i, label_i)
        self._episode[i], self._task[i], self._legs[i], self._steps[i] = self._started, compiled.formula, 0, 0
        self._started += 1
        self._running.add(i)
        self._goal[i] = None
        self._follow(i)

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        actions = self.policy.act(obs, labels)
        for i in sorted(self._running):
            self._follow(i)
        return actions

    def episode_ended(self, row: Any) -> None:
        """Close the leg of the sub-env whose episode `row` scores (its task and step count)."""
        formula = self.formulas.get(row.task)
        for i in sorted(self._running):
            if self._task[i] == formula and self._steps[i] == row.steps:
                self._close(i)
                self._running.discard(i)
                return

    def finish(self) -> None:
        for i in list(self._open):
            self._close(i)

    def _stepped(self, positions: np.ndarray, labels: np.ndarray) -> None:
        for i in self._running:
            self._steps[i] += 1
        for i, leg in self._open.items():
            leg.steps += 1
            leg.path += float(np.linalg.norm(positions[i] - leg.last))
            leg.last = positions[i].copy()
            leg.entered = leg.entered or bool(labels[i][self.propositions.index(leg.zone)])
            leg.violated = leg.violated or any(bool(labels[i][self.propositions.index(c)]) for c in leg.forbidden)

    def _follow(self, i: int) -> None:
        """Open a new leg where sub-env i's goal has changed."""
        goal = self.policy.current_goal(i)
        if goal == self._goal.get(i):
            return
        self._close(i)
        self._goal[i] = goal
        zone = zone_of(goal, self._colours)
        if zone is None or goal is None:
            return
        position = self.env.robot_pos[i].copy()
        zones = self.env.layout(i)["zones"]
        centres = np.asarray(zones[zone], dtype=float)
        distance = float(np.min(np.linalg.norm(centres - position, axis=1))) - self.radius
        forbidden = forbidden_of(goal, self._colours)
        blocked = blocked_at_start(position, zones, zone, forbidden)
        self._open[i] = _Leg(self._episode[i], self._legs[i], goal, zone, max(distance, 0.0), position, forbidden=forbidden, blocked=blocked)
        self._legs[i] += 1

    def _close(self, i: int) -> None:
        leg = self._open.pop(i, None)
        if leg is None:
            return
        speed = leg.path / leg.steps * STEPS_PER_SECOND if leg.steps else 0.0
        self.rows.append({
            "method": self.method, "suite": "", "task": self._task[i], "episode": leg.episode, "leg": leg.index,
            "goal": str(leg.goal), "zone": leg.zone, "start_distance": round(leg.start_distance, 4), "steps": leg.steps,
            "entered": int(leg.entered), "path": round(leg.path, 4), "speed": round(speed, 4),
            **constraint_cells(leg.forbidden, leg.blocked, leg.violated),
        })  # fmt: skip


def record(
    policy: Any, suite: TaskSuite, *, episodes: int, num_envs: int, seed: int, env_kwargs: dict[str, Any],
    goal_space: GoalSpace = GoalSpace.FULL, exclusive: bool = False,
) -> list[dict[str, Any]]:  # fmt: skip
    """The legs of `episodes` episodes per task of `suite` (a ZoneEnv suite)."""
    env = make_vector_env(suite.env, min(num_envs, episodes * len(suite.tasks)), env_kwargs)
    if not isinstance(env, ZoneVectorEnv):
        env.close()
        raise PolicyLoadError(f"suite {suite.name!r} runs on {suite.env!r}, not on ZoneEnv")
    recorder = LegRecorder(policy, env, float(env.params.zone_radius))
    recorder.formulas = {name: c.formula for name, c in compile_suite(suite, goal_space, exclusive=exclusive).items()}
    try:
        evaluate_suite(recorder, suite, episodes=episodes * len(suite.tasks), seed=seed, num_envs=num_envs,
                       goal_space=goal_space, exclusive=exclusive, env_kwargs=env_kwargs, env=recorder.watch(), on_row=recorder.episode_ended)  # fmt: skip
    finally:
        env.close()
    recorder.finish()
    return [{**row, "suite": suite.name} for row in recorder.rows]


# ---- what training practised ------------------------------------------------------------------------


def replay_legs(run: Path, after: int = 0, before: int | None = None) -> list[dict[str, Any]]:
    """The legs a run practised: every goal segment in its checkpoint's replay (begun from env step
    `after` on, and before `before`) whose goal asks for one zone, with the start distance decoded
    from the lidar of its first observation (`ZoneOracle.zones`, the env's own sensor model;
    robot-centred), whether the zone was entered before the segment ended, and the
    CONSTRAINT_COLUMNS from the same decoded zones and labels."""
    import torch

    from ltlx.config.run_dir import load_run_config
    from ltlx.envs.zones.params import variant_params
    from ltlx.eval.loaders import ZONE_VARIANTS
    from ltlx.eval.zones_oracle import ZoneOracle
    from ltlx.taskgraph.goals import GoalLayout
    from ltlx.train.checkpoint import CHECKPOINT_NAME

    config = load_run_config(run)
    if config.env.name not in ZONE_VARIANTS:
        raise PolicyLoadError(f"{run} trained on {config.env.name!r}, not on ZoneEnv")
    params = variant_params(ZONE_VARIANTS[config.env.name])
    decoder = ZoneOracle(params)
    layout = GoalLayout(params.propositions, config.task_graph.goal_space)
    state = torch.load(run / CHECKPOINT_NAME, map_location="cpu", weights_only=True)
    buffer = state["buffer"]
    data = {k: buffer["data"][k].numpy() for k in ("obs", "goal", "label", "seg_start", "seg_end")}
    total, stored = int(buffer["total"]), len(data["seg_start"])
    oldest = total - stored
    colours = frozenset(params.propositions)
    rows: list[dict[str, Any]] = []
    for begin in np.unique(data["seg_start"]):
        if begin < max(oldest, after) or (before is not None and begin >= before):
            continue  # partly overwritten, or outside the window asked for
        slot = int(begin) % stored if total > stored else int(begin)
        goal = layout.decode(data["goal"][slot])
        zone = zone_of(goal, colours)
        if zone is None:
            continue
        zones = decoder.zones(data["obs"][slot])
        centres = zones[zone]
        if not centres:
            continue
        end = int(data["seg_end"][slot])
        span = np.arange(int(begin), end) % stored if total > stored else np.arange(int(begin), end)
        distance = min(float(np.linalg.norm(c)) for c in centres) - params.zone_radius
        forbidden = forbidden_of(goal, colours)
        labels = data["label"][span]
        violated = any(labels[:, params.propositions.index(c)].any() for c in forbidden)
        rows.append({
            "method": f"training ({run.name})", "suite": "replay", "task": "", "episode": int(begin), "leg": 0, "goal": str(goal),
            "zone": zone, "start_distance": round(max(distance, 0.0), 4), "steps": end - int(begin),
            "entered": int(labels[:, params.propositions.index(zone)].any()), "path": "", "speed": "",
            **constraint_cells(forbidden, blocked_at_start(np.zeros(2), zones, zone, forbidden), violated),
        })  # fmt: skip
    return rows


def chance_on_the_line(layouts: int) -> float:
    """The share of `layouts` start states with a forbidden zone on the line (module docstring)."""
    import random

    rng = random.Random(0)
    env = make_vector_env("zones", 1)
    colours = list(env.propositions)
    blocked = 0
    try:
        for seed in range(layouts):
            env.reset(seed=[seed])
            layout = env.layout(0)
            forbidden, target = rng.sample(colours, 2)
            blocked += blocked_at_start(np.asarray(layout["robot_pos"], dtype=float), layout["zones"], target, (forbidden,))
    finally:
        env.close()
    return blocked / layouts


# ---- the summary -----------------------------------------------------------------------------------


def _by_method_and_suite(rows: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """The rows grouped under "method | suite", the first two cells of a table row, in file order."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(f"{row['method']} | {row['suite']}", []).append(row)
    return groups


def tables(rows: list[dict[str, Any]]) -> str:
    """The Markdown tables: `summary`, `by_distance`, then `by_constraint` where rows carry CONSTRAINT_COLUMNS."""
    out = summary(rows) + "\n\n" + by_distance(rows)
    constrained = by_constraint(rows)
    return out + "\n\n" + constrained if constrained else out


def summary(rows: list[dict[str, Any]]) -> str:
    """One Markdown row per method and suite (module docstring)."""
    lines = [
        f"| method | suite | legs (from ≥ {MIN_DISTANCE} m) | entered | steps per metre, entered (median) | mean speed, entered (m/s) "
        f"| not entered after ≥ {LONG_LEG} steps | parked |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for method, legs in _by_method_and_suite(rows).items():
        far = [r for r in legs if float(r["start_distance"]) >= MIN_DISTANCE]
        entered = [r for r in far if int(r["entered"])]
        per_metre = [int(r["steps"]) / float(r["start_distance"]) for r in entered]
        speed = [float(r["speed"]) for r in entered if r["speed"] != ""]
        long = sum(1 for r in far if not int(r["entered"]) and int(r["steps"]) >= LONG_LEG)
        parked = sum(1 for r in far if r["speed"] != "" and int(r["steps"]) >= PARKED_STEPS and float(r["speed"]) < PARKED_SPEED)
        median = f"{np.median(per_metre):.0f}" if per_metre else "–"
        mean_speed = f"{np.mean(speed):.2f}" if speed else "–"
        lines.append(f"| {method} | {len(far)} | {len(entered)} | {median} | {mean_speed} | {long} | {parked} |")
    return "\n".join(lines)


DISTANCE_BINS = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, math.inf)


def by_distance(rows: list[dict[str, Any]]) -> str:
    """Markdown: per method and suite, the legs entered out of those begun in each band of start distance."""
    bands = list(zip(DISTANCE_BINS[:-1], DISTANCE_BINS[1:], strict=True))
    head = " | ".join(f"{lo:g}–{hi:g} m" if hi < math.inf else f"≥ {lo:g} m" for lo, hi in bands)
    lines = [f"| method | suite | legs entered / begun from {head} |", "|---|---|" + "---:|" * len(bands)]
    for method, legs in _by_method_and_suite(rows).items():
        cells = []
        for lo, hi in bands:
            band = [r for r in legs if lo <= float(r["start_distance"]) < hi]
            cells.append(f"{sum(int(r['entered']) for r in band)}/{len(band)}")
        lines.append(f"| {method} | {' | '.join(cells)} |")
    return "\n".join(lines)


def by_constraint(rows: list[dict[str, Any]]) -> str:
    """Markdown: per method and suite, the legs that forbid a zone, split by whether one lay on the
    line when the leg began: how many, and the shares that entered the leg's zone and that entered
    a forbidden one. Empty when no row carries CONSTRAINT_COLUMNS."""
    lines = [
        "| method | suite | legs forbidding a zone | with one on the line | … entered their zone | … entered a forbidden one "
        "| off the line: entered their zone | … entered a forbidden one |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for method, legs in _by_method_and_suite(rows).items():
        constrained = [r for r in legs if r.get("forbidden")]
        if not constrained:
            continue
        on = [r for r in constrained if int(r["blocked"])]
        off = [r for r in constrained if not int(r["blocked"])]

        def share(group: list[dict[str, Any]], column: str) -> str:
            return f"{sum(int(r[column]) for r in group) / len(group):.2f}" if group else "–"

        lines.append(
            f"| {method} | {len(constrained)} | {len(on)} ({len(on) / len(constrained):.0%}) | {share(on, 'entered')} "
            f"| {share(on, 'violated')} | {share(off, 'entered')} | {share(off, 'violated')} |"
        )
    return "\n".join(lines) if len(lines) > 2 else ""


def _median(values: list[float], digits: int) -> str:
    return f"{np.median(values):.{digits}f}" if values else "–"


def by_task(rows: list[dict[str, Any]]) -> str:
    """Markdown: per method and task, every leg (from any distance): how far its zone was when it
    began, how long the entered ones took and how far they drove against the straight line, and
    the steps spent on legs that never entered their zone. A patrol's visits are its laps, so
    these say whether a method loses them on longer legs, slower ones or failed ones."""
    lines = [
        "| method | task | legs | entered | start distance, median (m) | steps of an entered leg, median "
        f"| path / start distance, entered from ≥ {MIN_DISTANCE} m (median) | steps on legs not entered |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["method"], row["task"]), []).append(row)
    for (method, task), legs in groups.items():
        entered = [r for r in legs if int(r["entered"])]
        detour = [float(r["path"]) / float(r["start_distance"]) for r in entered if float(r["start_distance"]) >= MIN_DISTANCE]
        lost = sum(int(r["steps"]) for r in legs if not int(r["entered"]))
        lines.append(
            f"| {method} | `{task.replace('|', chr(92) + '|')}` | {len(legs)} | {len(entered)} | {_median([float(r['start_distance']) for r in legs], 2)} "
            f"| {_median([int(r['steps']) for r in entered], 0)} | {_median(detour, 2)} | {lost} |"
        )
    return "\n".join(lines)


def read_rows(paths: list[Path]) -> list[dict[str, Any]]:
    return [row for path in paths for row in read_csv_rows(path, COLUMNS, "zone_legs")]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path, help="a trained ltlx run folder")
    who.add_argument("--method", choices=["oracle"], help="the scripted reference")
    who.add_argument("--replay", type=Path, help="a trained run folder: the legs its checkpoint's replay holds")
    who.add_argument("--summarise", type=Path, nargs="+", metavar="CSV", help="tabulate leg CSVs written before")
    who.add_argument("--chance", type=int, metavar="N", help="the share of N random start states with a forbidden zone on the line")
    parser.add_argument("--after", type=int, default=0, help="with --replay: only segments begun from this env step on")
    parser.add_argument("--before", type=int, default=None, help="with --replay: only segments begun before this env step")
    parser.add_argument("--label", default=None, help="the rows' method name (default: the policy's method, e.g. ltlx)")
    parser.add_argument("--suite", action="append", default=[], help="ZoneEnv suite(s) to drive (repeatable)")
    parser.add_argument("--episodes", type=int, default=3, help="episodes per task (as ltlx eval --episodes)")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--out", type=Path, help="the leg CSV (with --summarise: the Markdown table)")
    parser.add_argument("--by-task", action="store_true", help="with --summarise: also a table per method and task")
    args = parser.parse_args(argv)
    try:
        if args.chance is not None:
            if args.chance < 1:
                parser.error("--chance needs at least one layout")
            print(f"{chance_on_the_line(args.chance):.4f} of {args.chance} start states: a forbidden zone on the line to the target")
            return 0
        if args.summarise:
            rows = read_rows(args.summarise)
            table = tables(rows) + ("\n\n" + by_task(rows) if args.by_task else "")
            print(table)
            if args.out is not None:
                with atomic_path(args.out) as tmp:
                    Path(tmp).write_text(table + "\n")
            return 0
        if args.out is None or (args.replay is None and not args.suite):
            parser.error("--out (and, to drive a policy, --suite) are needed to record legs")
        rows: list[dict[str, Any]] = []
        if args.replay is not None:
            rows = replay_legs(args.replay, args.after, args.before)
        registry = load_registry()
        for name in args.suite if args.replay is None else ():
            suite = registry.suite(name)
            if args.run is not None:  # loaded afresh per suite, so no suite's result depends on the one before
                policy, config = load_run_policy(args.run)
                setting = {"seed": config.seed, "env_kwargs": dict(config.env.kwargs), "goal_space": config.task_graph.goal_space,
                           "exclusive": config.task_graph.exclusive}
            else:
                policy, setting = scripted_policy("oracle", suite.env), {"seed": 0, "env_kwargs": {}}
            rows += record(policy, suite, episodes=args.episodes, num_envs=args.num_envs, **setting)
    except (PolicyLoadError, ValueError, KeyError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.label is not None:
        rows = [{**row, "method": args.label} for row in rows]
    write_csv_atomic(args.out, COLUMNS + CONSTRAINT_COLUMNS, rows)
    print(tables(rows))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
