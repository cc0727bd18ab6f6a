"""Can a policy of the agent's view alone act optimally in each stage of the MiniGrid task?

The low-level learner pursues one subgoal at a time (the ladder's held subgoals: pick up the red
key, unlock the red door keeping it, drop it, pick up the green key, unlock the green door keeping
it) and sees the egocentric 7 × 7 view. Two states that show the same view and pursue the same
subgoal get the same action from a memoryless policy; if no action is optimal in both, that policy
is wrong in one of them. This script counts how often that happens, per stage, exactly:

* for each of `--layouts` drawn layouts (seeds 1,000,000 + k, the ladder's evaluation layouts) the
  optimal solver's plan fixes the world of each stage (where the keys lie, which doors are open);
* every pose (cell, direction) the agent could stand in within that world gets its distance to the
  stage's subgoal (value iteration over the solver's own dynamics, `ltlx.envs.minigrid.solver`;
  a step that changes the world otherwise leaves the stage and is not optimal) and its optimal
  actions, and its view from the env itself;
* a view is *aliased* when the poses showing it, over all layouts, share no optimal action.

`all poses` weighs every pose of a stage alike; `plan` counts the plan's own steps in the stage,
whose views are also read with a history of k distinct views (`ltlx.envs.history`, the last k
views along the plan, across stages): the share of those steps whose k views, with the subgoal,
still fit no single action.

    python3 benchmarks/minigrid_aliasing.py --layouts 200 --history 1 2 4 8 --out results/minigrid_ladder/aliasing.csv
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from dataclasses import dataclass
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ltlx.envs.minigrid import Action, TwoKeysTwoDoorsEnv
from ltlx.envs.minigrid.solver import CARRIED, LOCKED, SymbolicState, is_solved, read_state, solve, successor
from ltlx.files import write_csv_atomic
from minigrid_ladder import SUBGOALS, next_subgoal  # benchmarks/ is sys.path[0] when run as a script

STAGES = tuple(name for name, _ in SUBGOALS)
UNREACHED = 1 << 20


def stage_of(s: SymbolicState) -> int:
    """The subgoal the optimal order pursues in `s`; len(STAGES) once the task is done."""
    if is_solved(s):
        return len(STAGES)
    names = {n for n, on in (("holding_red_key", s.red_key == CARRIED), ("holding_green_key", s.green_key == CARRIED),
                             ("red_door_unlocked", s.red_door != LOCKED), ("green_door_unlocked", s.green_door != LOCKED)) if on}  # fmt: skip
    return next_subgoal(frozenset(names))


Pose = tuple[tuple[int, int], int]
GOAL = "goal"
"""A move that reaches the stage's subgoal."""


@dataclass(frozen=True)
class Stage:
    """One stage's world, seen pose by pose: where each action leads (another pose, `GOAL`, or
    None for a step that changes nothing or leaves the stage), the shortest distance to the
    subgoal, and the view. Poses that cannot reach the subgoal are left out."""

    index: int
    start: Pose
    moves: dict[Pose, tuple[Pose | str | None, ...]]
    dist: dict[Pose, int]
    views: dict[Pose, bytes]

    def excess(self, pose: Pose) -> np.ndarray:
        """Per action: the steps it adds to the shortest way (0: optimal; UNREACHED: a step that
        changes nothing or leaves the stage)."""
        cost = [UNREACHED if nxt is None else 1 if nxt == GOAL else 1 + self.dist.get(nxt, UNREACHED) for nxt in self.moves[pose]]  # type: ignore[arg-type]
        return np.minimum(np.asarray(cost) - self.dist[pose], UNREACHED)


def read_stage(env: TwoKeysTwoDoorsEnv) -> Stage:
    """The `Stage` of the env's current world, with the solver's dynamics."""
    layout, start = read_state(env)
    stage = stage_of(start)
    cells = [(x, y) for x in range(env.grid.width) for y in range(env.grid.height)
             if (cell := env.grid.get(x, y)) is None or cell.can_overlap()]  # fmt: skip
    moves: dict[Pose, tuple[Pose | str | None, ...]] = {}
    for pose in ((c, d) for c in cells for d in range(4)):
        s, out = start._replace(pos=pose[0], dir=pose[1]), []
        for action in Action:
            t = successor(layout, s, action)
            if stage_of(t) > stage:
                out.append(GOAL)
            elif t._replace(pos=start.pos, dir=start.dir) == start and t != s:
                out.append((t.pos, t.dir))
            else:
                out.append(None)
        moves[pose] = tuple(out)
    dist = dict.fromkeys(moves, UNREACHED)
    changed = True
    while changed:
        changed = False
        for pose, out in moves.items():
            best = min((1 if nxt == GOAL else 1 + dist[nxt] for nxt in out if nxt is not None), default=UNREACHED)  # type: ignore[index]
            if best < dist[pose]:
                dist[pose], changed = best, True
    reachable = {pose for pose, d in dist.items() if d < UNREACHED}
    saved, views = (env.agent_pos, env.agent_dir), {}
    for pose in reachable:
        env.agent_pos, env.agent_dir = pose
        views[pose] = env.gen_obs().tobytes()
    env.agent_pos, env.agent_dir = saved
    return Stage(stage, (start.pos, start.dir), {p: moves[p] for p in reachable}, {p: dist[p] for p in reachable}, views)


History = tuple[bytes, ...]
"""The last k distinct views, newest first."""


def histories(stage: Stage, length: int) -> dict[Pose, set[History]]:
    """Per pose, every history of `length` distinct views that can lead to it within the stage:
    walk back over moves that change the view, stop anywhere, and pad with the view where the walk
    stopped (as `ltlx.envs.history` pads at reset)."""
    before: dict[Pose, list[Pose]] = defaultdict(list)
    for pose, out in stage.moves.items():
        for nxt in out:
            if isinstance(nxt, tuple) and nxt in stage.views and stage.views[nxt] != stage.views[pose]:
                before[nxt].append(pose)
    chains: dict[Pose, set[tuple[Pose, ...]]] = {pose: {(pose,)} for pose in stage.views}
    for _ in range(length - 1):
        chains = {pose: found | {c + (p,) for c in found if len(c) == max(map(len, found)) for p in before[c[-1]]} for pose, found in chains.items()}
    return {pose: {tuple(stage.views[q] for q in c) + (stage.views[c[-1]],) * (length - len(c)) for c in found} for pose, found in chains.items()}


def history_policy(stages: Sequence[Stage], length: int) -> dict[tuple[int, History], int]:
    """A policy of the last `length` distinct views (1: of the view alone): per (stage, history),
    the action whose largest excess over the poses that history can lead to, in every layout, is
    smallest (the lowest action id among ties)."""
    worst: dict[tuple[int, History], np.ndarray] = {}
    for stage in stages:
        for pose, found in histories(stage, length).items():
            excess = stage.excess(pose)
            for h in found:
                key = (stage.index, h)
                worst[key] = np.maximum(worst[key], excess) if key in worst else excess
    return {key: int(np.argmin(w)) for key, w in worst.items()}


def rollout(stage: Stage, policy: dict[tuple[int, History], int], pose: Pose, length: int) -> int | None:
    """Steps `policy` takes from `pose` (nothing seen before it) to the subgoal; None if it stalls,
    leaves the stage or loops (it is deterministic: a pose and history seen twice is a loop)."""
    seen: set[tuple[Pose, History]] = set()
    history = (stage.views[pose],) * length
    steps = 0
    while (pose, history) not in seen:
        seen.add((pose, history))
        nxt = stage.moves[pose][policy[(stage.index, history)]]
        steps += 1
        if nxt == GOAL:
            return steps
        if nxt is None or nxt not in stage.moves:
            return None
        pose = nxt  # type: ignore[assignment]
        if stage.views[pose] != history[0]:
            history = (stage.views[pose], *history[:-1])
    return None


def trajectory_keys(stage: Stage, policy: dict[tuple[int, History], int], pose: Pose, length: int) -> list[tuple[int, History]]:
    """The (stage, history) keys `rollout` reads on its way from `pose`, in order, once each."""
    keys: list[tuple[int, History]] = []
    seen: set[tuple[Pose, History]] = set()
    history = (stage.views[pose],) * length
    while (pose, history) not in seen:
        seen.add((pose, history))
        key = (stage.index, history)
        if key not in keys:
            keys.append(key)
        nxt = stage.moves[pose][policy[key]]
        if not isinstance(nxt, tuple) or nxt not in stage.moves:
            break
        pose = nxt
        if stage.views[pose] != history[0]:
            history = (stage.views[pose], *history[:-1])
    return keys


def improve(stages: Sequence[Stage], policy: dict[tuple[int, History], int], length: int, rounds: int = 3) -> dict[tuple[int, History], int]:
    """Hill-climb `policy` on how many stage starts reach their subgoal: for each start that
    fails, try every action at each key its rollout reads, and keep a change that makes more
    starts of that stage succeed (none fewer counted over the stage). The built policy is myopic:
    it can choose, view by view, actions that are best one step ahead and close a loop."""
    policy = dict(policy)
    for index in range(len(STAGES)):
        mine = [st for st in stages if st.index == index]

        def reached() -> int:
            return sum(rollout(st, policy, st.start, length) is not None for st in mine)

        best = reached()
        for _ in range(rounds):
            before = best
            for st in mine:
                if rollout(st, policy, st.start, length) is not None:
                    continue
                for key in trajectory_keys(st, policy, st.start, length):
                    kept = policy[key]
                    for action in range(len(Action)):
                        if action == kept:
                            continue
                        policy[key] = action
                        score = reached()
                        if score > best:
                            best, kept = score, action
                    policy[key] = kept
                    if rollout(st, policy, st.start, length) is not None:
                        break
            if best == before:
                break
    return policy


def read_stages(layouts: int) -> tuple[list[Stage], int]:
    """The five stages of each drawn layout along its optimal plan, and how many layouts were left
    out because the plan leaves the subgoal order (it moves the green key out of the way before
    the red key is in hand)."""
    stages: list[Stage] = []
    skipped = 0
    for k in range(layouts):
        env = TwoKeysTwoDoorsEnv(observation="symbolic")
        env.reset(seed=1_000_000 + k)
        mine: list[Stage] = []
        for action in [*solve(env), None]:
            _, s = read_state(env)
            if not mine or stage_of(s) != mine[-1].index:
                if stage_of(s) == len(STAGES):
                    break
                mine.append(read_stage(env))
            if (s.pos, s.dir) not in mine[-1].moves:
                break
            env.step(int(action))
        env.close()
        if [st.index for st in mine] != list(range(len(STAGES))):
            skipped += 1
            continue
        stages += mine
    return stages, skipped


def measure(stages: Sequence[Stage], lengths: Sequence[int]) -> list[dict[str, object]]:
    """Per stage and history length: poses, aliased poses (their view fits no one optimal action),
    and how often the history policy reaches the subgoal, from every pose and from the stage's start."""
    rows: list[dict[str, object]] = []
    for length, searched in ((n, s) for n in lengths for s in (False, True)):
        policy = history_policy(stages, length)
        if searched:
            policy = improve(stages, policy, length)
        for index, name in enumerate(STAGES):
            mine = [st for st in stages if st.index == index]
            groups: dict[bytes, list[np.ndarray]] = defaultdict(list)
            for st in mine:
                for pose, view in st.views.items():
                    groups[view].append(st.excess(pose))
            aliased = sum(len(rows) for rows in groups.values() if np.max(np.asarray(rows), axis=0).min() > 0)
            row: dict[str, object] = {"stage": name, "history": length, "searched": searched, "layouts": len(mine), "poses": sum(len(st.views) for st in mine),
                                      "aliased_poses": aliased}  # fmt: skip
            for where, starts in (("all_poses", [(st, p) for st in mine for p in st.views]), ("stage_start", [(st, st.start) for st in mine])):
                runs = [(rollout(st, policy, p, length), st.dist[p]) for st, p in starts]
                done = [(n, d) for n, d in runs if n is not None]
                row[f"reaches_{where}"] = len(done) / len(runs)
                row[f"extra_steps_{where}"] = float(np.mean([n - d for n, d in done])) if done else float("nan")
            rows.append(row)
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=200, help="drawn layouts (seeds 1,000,000 + k)")
    parser.add_argument("--history", type=int, nargs="+", default=[1, 2, 3], help="history lengths of the policies to build (1: the view alone)")
    parser.add_argument("--out", type=Path, help="CSV to write")
    args = parser.parse_args(argv)
    stages, skipped = read_stages(args.layouts)
    rows = measure(stages, args.history)
    print(f"{args.layouts - skipped} layouts ({skipped} left out: their optimal plan leaves the subgoal order)")
    print("| stage | history | hill-climbed | poses | aliased views' poses | policy reaches the subgoal: from every pose; from the stage's start | extra steps: every pose; start |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['stage']} | {r['history']} | {'yes' if r['searched'] else 'no'} | {r['poses']} | {r['aliased_poses']} ({r['aliased_poses'] / r['poses']:.0%}) | "
              f"{r['reaches_all_poses']:.1%}; {r['reaches_stage_start']:.1%} | {r['extra_steps_all_poses']:.2f}; {r['extra_steps_stage_start']:.2f} |")  # fmt: skip
    if args.out:
        write_csv_atomic(args.out, list(rows[0]), rows)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
