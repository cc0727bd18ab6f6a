"""Diagnostic ladder for MiniGrid two keys / two doors: which rung of the method fails?

    (a) oracle high level: the low-level learner alone (Double DQN + HER with the `minigrid`
        experiment's settings, symbolic observations) pursuing the optimal subgoal order as its
        goals: pick up the red key, unlock the red door, drop the key, pick up the green key,
        unlock the green door. Does the learner manage each step?
    (b) the ltlx explorer and (c) Proto-goal RL: their run folders (`ltlx train minigrid
        --preset symbolic`, `ltlx train minigrid-protogoal --preset symbolic`), read back.

Rung (a) is trained here, on the run engine (`ltlx.train.lowlevel.train_lowlevel`); every
`--eval-every` steps it runs greedy episodes on fixed layouts, choosing each next subgoal from the
state's label as the oracle would, and writes per-subgoal success (how often a subgoal that was
set got reached) and task success to OUT/oracle_seed{K}.csv. `--layout reference` trains and
evaluates on the paper's one fixed layout instead of a layout drawn per episode (the variant name
then starts with `reference`). `--subgoals held` gives each door's subgoal a maintain literal,
keep its key in hand, so that dropping the key ends the pursuit (R = -1) instead of leaving the
agent pursuing a door it can no longer open. For (b) and (c) the same table comes
from the run's goals.csv (the pursuits of each subgoal's goal during training, per log row) and its
eval/minigrid-unlock.csv (task success): `--runs RUN [RUN ...]` writes OUT/<run name>.csv.

    python3 benchmarks/minigrid_ladder.py oracle --steps 300000 --seed 0 --out results/minigrid_ladder
    python3 benchmarks/minigrid_ladder.py oracle --variant onehot --set agent.dqn.encoder=onehot ...
    python3 benchmarks/minigrid_ladder.py oracle --layout reference ...   # the paper's single layout
    python3 benchmarks/minigrid_ladder.py oracle --subgoals held ...      # door goals keep their key
    python3 benchmarks/minigrid_ladder.py evaluate --run results/minigrid_ladder/oracle_seed0_run --eval-epsilon 0 0.05 0.1
    python3 benchmarks/minigrid_ladder.py runs --runs results/runs/minigrid/<run> --out results/minigrid_ladder
    python3 benchmarks/minigrid_ladder.py visits --runs RUN [RUN ...] --out results/minigrid_ladder [--last 100000]
    python3 benchmarks/minigrid_ladder.py stages OUT/visits_*.csv --out stages.md
    python3 benchmarks/minigrid_ladder.py stages --group A A/visits_*.csv --group B B/visits_*.csv
    python3 benchmarks/minigrid_ladder.py pursued --runs RUN [RUN ...] --stage "red door unlocked"

`visits` reads a run's replay buffer from its checkpoint and counts the transitions in each stage
on the way to the task (red key held, red door open, ..., facing the green door with the green
key, green door open): a learner cannot master a stage its data never reaches. `stages` tables
those files over seeds: per stage, each method's share of replay steps, seed by seed and on
average, and Welch's test of ltlx against Proto-goal RL where both have two seeds or more
(`--group NAME FILE...`: two settings of one method instead, the first two groups tested).
`pursued` reads the same buffer for one stage: which edge goals the learner was handed there, on
how many steps, and how many of those pursuits reached their goal there.
`rungs` sets oracle-rung files side by side: per subgoal, successes / attempts at every
evaluation point and over all of them; `guards` does the same for `evaluate` files of checkpoints
evaluated with and without `agent.dqn.loop_guard` (`--loop-guard` / `--no-loop-guard`), with the
share of each subgoal's steps that took a pose again. `evaluate` also counts, per subgoal, the attempts that let
go of the key its held form keeps.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import functools
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ltlx.agents.build import make_learner
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.cli.output import emit_report
from ltlx.config.registry import load_registry
from ltlx.config.run_dir import load_run_config
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.files import read_csv_rows, write_csv_atomic
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, goal_reward
from ltlx.train.lowlevel import LowLevelConfig, train_lowlevel
from ltlx.train.seeding import seed_everything

PROPS = ENVS["minigrid"].propositions
SUBGOALS: tuple[tuple[str, Goal], ...] = (
    ("pick up red key", Goal.of(reach={"holding_red_key": True})),
    ("unlock red door", Goal.of(reach={"red_door_unlocked": True})),
    ("drop red key", Goal.of(reach={"holding_red_key": False})),
    ("pick up green key", Goal.of(reach={"holding_green_key": True})),
    ("unlock green door", Goal.of(reach={"green_door_unlocked": True})),
)
HELD_SUBGOALS: tuple[tuple[str, Goal], ...] = (
    SUBGOALS[0],
    ("unlock red door", Goal.of(reach={"red_door_unlocked": True}, maintain={"holding_red_key": True})),
    SUBGOALS[2],
    SUBGOALS[3],
    ("unlock green door", Goal.of(reach={"green_door_unlocked": True}, maintain={"holding_green_key": True})),
)
"""The same order with each door's goal keeping its key in hand until the door opens, as an optimal
solver does: dropping the key on the way is then a violation (R = -1) that ends the goal and hands
the agent the subgoal of picking the key up again, instead of a pursuit of a door it can no longer
open that runs on to its time limit."""
SUBGOAL_SETS = {"bare": SUBGOALS, "held": HELD_SUBGOALS}
COLUMNS = ("rung", "seed", "env_step", "subgoal", "attempts", "successes", "success_rate")


def next_subgoal(names: frozenset[str]) -> int:
    """The index in SUBGOALS of what the optimal solver does next from a state with label `names`."""
    if "red_door_unlocked" not in names:
        return 1 if "holding_red_key" in names else 0
    if "holding_red_key" in names:
        return 2
    return 4 if "holding_green_key" in names else 3


class OracleSubgoals:
    """A `GoalSampler`: the next subgoal of the optimal order, read from each sub-env's label."""

    def __init__(self, layout: GoalLayout, subgoals: Sequence[tuple[str, Goal]] = SUBGOALS) -> None:
        self.codec = LabelCodec(layout.propositions)
        self.subgoals = subgoals

    def sample(self, env_ids: np.ndarray, obs: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> list[Goal]:
        return [self.subgoals[next_subgoal(self.codec.names(row))][1] for row in np.asarray(labels, dtype=bool)]


def env_kwargs(layout: str, observation: str = "symbolic", history: int = 1) -> dict[str, object]:
    """The symbolic env (the agent's view, or the whole grid with `observation="full"`) with a layout
    drawn per episode ("random") or a named fixed one; with `history` > 1, the learner sees that
    many distinct observations, newest first (`ltlx.envs.history`)."""
    return {"observation": observation} | ({} if layout == "random" else {"layout": layout}) | ({"history": history} if history > 1 else {})


@dataclass(frozen=True)
class LadderOutcome:
    attempts: np.ndarray
    """Per subgoal: how often it was set."""
    successes: np.ndarray
    """Per subgoal: how often it was reached."""
    task_success: float
    self_loop_share: float
    """Share of the steps (those that did not end an episode) after which the observation was the
    same as before: an action that changed nothing. In a deterministic env a greedy policy that
    takes one takes it again, so a high share means pursuits stalled in place until they timed out."""
    let_go: np.ndarray
    """Per subgoal: the attempts during which the agent let go of the key that the subgoal's held
    form (`HELD_SUBGOALS`) keeps, i.e. dropped the key it was to open a door with."""
    steps: np.ndarray
    """Per subgoal: the steps taken while it was set."""
    revisits: np.ndarray
    """Per subgoal: those of its steps that did not end the attempt and left the agent in a pose
    (cell and direction) it had already taken during the same attempt. A shortest path revisits none; a policy going
    round a loop of views it cannot tell apart revisits nearly every step after the first lap."""


def above_floor(agent: object, obs: np.ndarray, goals: np.ndarray, num_actions: int, floor: float) -> np.ndarray:
    """Bool (n, num_actions): the actions with Q(s, g, a) > `floor`, every action in rows where
    none is. With R in {-1, 0, 1} and termination, Q near -1 predicts a broken maintain literal,
    so a floor of -0.5 keeps a random step from dropping the key a door's goal keeps
    (`agent.dqn.random_action_floor` is the same rule for the learner's exploring steps)."""
    n = len(obs)
    q = np.stack([agent.action_value(obs, goals, np.full(n, a)) for a in range(num_actions)], axis=1)  # type: ignore[attr-defined]
    allowed = q > floor
    allowed[~allowed.any(axis=1)] = True
    return allowed


def ladder_episodes(
    agent: object, layout: GoalLayout, *, episodes: int, seed: int, num_envs: int, epsilon: float = 0.0, env_layout: str = "random",
    observation: str = "symbolic", subgoals: Sequence[tuple[str, Goal]] = SUBGOALS, random_floor: float | None = None, history: int = 1,
) -> LadderOutcome:
    """Episodes on layouts seed .. seed + episodes - 1 (or all on the fixed `env_layout`) with the
    oracle's subgoals, acting greedily (or uniformly at random with probability `epsilon`, from a
    generator seeded by `seed`). A subgoal ends when reached or, for `HELD_SUBGOALS`, when its
    maintain literal breaks; either way the oracle then sets the next one from the label. With
    `random_floor`, a random action is drawn among those the learner values above the floor
    (`above_floor`), all where none is."""
    env = make_vector_env("minigrid", num_envs, env_kwargs(env_layout, observation, history))
    rng = np.random.default_rng(seed)
    codec = LabelCodec(layout.propositions)
    attempts, successes = np.zeros(len(SUBGOALS), dtype=np.int64), np.zeros(len(SUBGOALS), dtype=np.int64)
    let_go = np.zeros(len(SUBGOALS), dtype=np.int64)
    subgoal_steps, revisits = np.zeros(len(SUBGOALS), dtype=np.int64), np.zeros(len(SUBGOALS), dtype=np.int64)
    held = layout.encode_many(goal for _, goal in HELD_SUBGOALS)
    solved, steps, unchanged = 0, 0, 0
    for start in range(0, episodes, num_envs):
        n = min(num_envs, episodes - start)
        obs, info = env.reset(seed=[seed + start + k for k in range(num_envs)])
        agent.forget(np.arange(num_envs))  # type: ignore[attr-defined]
        current = [next_subgoal(codec.names(row)) for row in codec.matrix(info["label"], num_envs)]
        for i in range(n):
            attempts[current[i]] += 1
        dropped = np.zeros(num_envs, dtype=bool)  # this attempt has let go of its key
        poses: list[set[tuple[int, int, int]]] = [{agent_pose(env, i)} for i in range(num_envs)]  # taken in this attempt
        active = np.arange(num_envs) < n
        while active.any():
            goals = layout.encode_many(subgoals[k][1] for k in current)
            actions = agent.act(obs, goals, explore=False, step=0)  # type: ignore[attr-defined]
            random = np.flatnonzero(rng.random(num_envs) < epsilon)
            if random_floor is None:
                actions[random] = rng.integers(env.single_action_space.n, size=len(random))
            elif len(random):
                allowed = above_floor(agent, obs[random], goals[random], int(env.single_action_space.n), random_floor)
                actions[random] = [rng.choice(np.flatnonzero(row)) for row in allowed]
            before = obs
            obs, _, terminated, truncated, info = env.step(actions)
            labels = codec.matrix(info["label"], num_envs)
            going = active & ~terminated & ~truncated
            steps += int(going.sum())
            unchanged += int((going & (obs == before).reshape(num_envs, -1).all(axis=1)).sum())
            reward, _ = goal_reward(labels, goals, layout)
            kept, _ = goal_reward(labels, held[current], layout)
            for i in np.flatnonzero(active):
                subgoal_steps[current[i]] += 1
                if not (terminated[i] or truncated[i]) and reward[i] == 0:  # a step that ends the attempt is no revisit
                    pose = agent_pose(env, i)
                    revisits[current[i]] += pose in poses[i]
                    poses[i].add(pose)
                if kept[i] < 0 and not dropped[i]:
                    let_go[current[i]] += 1
                    dropped[i] = True
                if terminated[i]:  # the env ends the episode when the whole task holds
                    successes[current[i]] += 1
                    solved += 1
                    active[i] = False
                elif truncated[i]:
                    active[i] = False
                elif reward[i] != 0:
                    successes[current[i]] += int(reward[i] > 0)
                    current[i] = next_subgoal(codec.names(labels[i]))
                    attempts[current[i]] += 1
                    dropped[i] = False
                    poses[i] = {agent_pose(env, i)}
    env.close()
    return LadderOutcome(attempts, successes, solved / episodes, unchanged / steps if steps else float("nan"), let_go, subgoal_steps, revisits)


def agent_pose(env: object, index: int) -> tuple[int, int, int]:
    """(x, y, direction) of sub-env `index`'s agent in a SyncVectorEnv of the MiniGrid env."""
    base = env.envs[index].unwrapped  # type: ignore[attr-defined]
    return int(base.agent_pos[0]), int(base.agent_pos[1]), int(base.agent_dir)


def write_rows(path: Path, rows: Sequence[dict[str, object]]) -> None:
    new = not path.exists()
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            writer.writeheader()
        writer.writerows(rows)


def train_oracle_rung(args: argparse.Namespace) -> None:
    config = load_registry().experiment("minigrid", [f"env.kwargs={{observation: {args.observation}}}", "agent.dqn.encoder=flat", *args.set])
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    seed_everything(args.seed)
    env = make_vector_env("minigrid", config.env.num_envs, env_kwargs(args.layout, args.observation, args.history))
    agent = make_learner("dqn", env.single_observation_space, env.single_action_space, layout.dim,
                         sac=config.agent.sac, dqn=config.agent.dqn, reach_mask=layout.reach_mask,
                         proposition_inputs=ENVS["minigrid"].proposition_blocks(config.env.kwargs) or None)  # fmt: skip
    buffer = SegmentReplayBuffer(
        obs_shape=tuple(env.single_observation_space.shape), obs_dtype=env.single_observation_space.dtype, action_shape=(),
        action_dtype=np.int64, layout=layout, reward_fn=functools.partial(goal_reward, layout=layout),
        config=config.agent.replay, gamma=config.agent.dqn.gamma,
    )  # fmt: skip
    low = LowLevelConfig(
        total_steps=args.steps, seed=args.seed, learner=config.agent, goal_timeout=config.explorer.edge_step_budget,
        eval_every=args.eval_every, eval_episodes=8, checkpoint_every=args.eval_every,
    )  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    variant = "-".join(v for v in (args.layout if args.layout != "random" else "", args.observation if args.observation != "symbolic" else "",
                                   args.subgoals if args.subgoals != "bare" else "", f"hist{args.history}" if args.history > 1 else "",
                                   args.variant) if v)  # fmt: skip
    name = f"oracle{'-' + variant if variant else ''}_seed{args.seed}"
    table = args.out / f"{name}.csv"
    done = set()
    if table.exists():
        with table.open(newline="") as f:
            done = {int(r["env_step"]) for r in csv.DictReader(f)}

    def on_evaluate(step: int, learner: object) -> None:
        if step in done:
            return
        outcome = ladder_episodes(learner, layout, episodes=args.episodes, seed=1_000_000, num_envs=8,
                                  epsilon=args.eval_epsilon, env_layout=args.layout, observation=args.observation,
                                  subgoals=SUBGOAL_SETS[args.subgoals], history=args.history)  # fmt: skip
        attempts, successes, task = outcome.attempts, outcome.successes, outcome.task_success
        rung = name.rsplit("_seed", 1)[0]
        rows = [
            {"rung": rung, "seed": args.seed, "env_step": step, "subgoal": subgoal, "attempts": int(a), "successes": int(s),
             "success_rate": s / a if a else float("nan")}
            for (subgoal, _), a, s in zip(SUBGOALS, attempts, successes, strict=True)
        ]  # fmt: skip
        rows.append({"rung": rung, "seed": args.seed, "env_step": step, "subgoal": "task", "attempts": args.episodes,
                     "successes": round(task * args.episodes), "success_rate": task})  # fmt: skip
        write_rows(table, rows)
        print(f"step {step:>8}: task {task:.2f}  " + "  ".join(f"{g} {s}/{a}" for (g, _), a, s in zip(SUBGOALS, attempts, successes, strict=True)), flush=True)

    train_lowlevel(
        env, agent, buffer, OracleSubgoals(layout, SUBGOAL_SETS[args.subgoals]), low, run_dir=args.out / f"{name}_run", resume=True,
        on_evaluate=on_evaluate,
    )  # fmt: skip


EVALUATE_COLUMNS = ("run", "env_step", "self_loop_guard", "eval_epsilon", "subgoal", "attempts", "successes", "success_rate", "self_loop_share",
                    "let_go", "eval_floor", "steps", "revisits", "loop_guard")  # fmt: skip


def ladder_learner(run: Path, overrides: Sequence[str], observation: str = "symbolic", history: int = 1) -> tuple[object, int]:
    """The low-level learner saved in a run folder and the env step it was saved at: an explorer
    run's task policy (RUN/policy.pt) or the oracle rung's checkpoint (trained with `overrides`)."""
    from ltlx.explorer.policy import POLICY_NAME, load_task_policy
    from ltlx.train.checkpoint import CHECKPOINT_NAME, load_checkpoint

    if (run / POLICY_NAME).is_file():
        policy = load_task_policy(run)
        return policy.explorer.agent, int(policy.env_step)
    config = load_registry().experiment("minigrid", [f"env.kwargs={{observation: {observation}}}", "agent.dqn.encoder=flat", *overrides])
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    env = make_vector_env("minigrid", 1, env_kwargs("random", observation, history))
    agent = make_learner("dqn", env.single_observation_space, env.single_action_space, layout.dim,
                         sac=config.agent.sac, dqn=config.agent.dqn, reach_mask=layout.reach_mask,
                         proposition_inputs=ENVS["minigrid"].proposition_blocks(config.env.kwargs) or None)  # fmt: skip
    state = load_checkpoint(run / CHECKPOINT_NAME)
    agent.load_state_dict(state["agent"])
    return agent, int(state["loop"]["step"])


def evaluate_checkpoint(args: argparse.Namespace) -> None:
    """Rung (a)'s evaluation of a saved learner at several evaluation ε: what a little randomness
    does to the same weights. The learner may be an explorer run's: then this is its low-level
    policy handed the oracle's subgoals, which separates a learner that cannot reach the subgoals
    from a high level that does not pose them."""
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    agent, step = ladder_learner(args.run, args.set, args.observation, args.history)
    if args.self_loop_guard is not None:
        agent.config = dataclasses.replace(agent.config, self_loop_guard=args.self_loop_guard)  # type: ignore[attr-defined]
    if args.loop_guard is not None:
        agent.config = dataclasses.replace(agent.config, loop_guard=args.loop_guard)  # type: ignore[attr-defined]
    rows: list[dict[str, object]] = []
    for epsilon in args.eval_epsilon:
        outcome = ladder_episodes(agent, layout, episodes=args.episodes, seed=1_000_000, num_envs=8, epsilon=epsilon,
                                  env_layout=args.layout, observation=args.observation, subgoals=SUBGOAL_SETS[args.subgoals],
                                  random_floor=args.eval_floor, history=args.history)  # fmt: skip
        named = [*zip((g for g, _ in SUBGOALS), outcome.attempts.tolist(), outcome.successes.tolist(), outcome.let_go.tolist(),
                      outcome.steps.tolist(), outcome.revisits.tolist(), strict=True),
                 ("task", args.episodes, round(outcome.task_success * args.episodes), "", int(outcome.steps.sum()), int(outcome.revisits.sum()))]  # fmt: skip
        guard = agent.config.self_loop_guard  # type: ignore[attr-defined]
        rows += [{"run": args.run.name, "env_step": step, "self_loop_guard": guard, "eval_epsilon": epsilon, "subgoal": g, "attempts": a, "successes": s,
                  "success_rate": s / a if a else float("nan"), "self_loop_share": outcome.self_loop_share, "let_go": dropped,
                  "eval_floor": "" if args.eval_floor is None else args.eval_floor, "steps": n, "revisits": back,
                  "loop_guard": agent.config.loop_guard}  # type: ignore[attr-defined]
                 for g, a, s, dropped, n, back in named]  # fmt: skip
        print(f"eval ε {epsilon}: task {outcome.task_success:.2f}  self-loop steps {outcome.self_loop_share:.0%}  "
              + "  ".join(f"{g} {s}/{a}" + (f" (let go of the key {dropped})" if dropped else "") + (f" (revisits {back}/{n})" if n else "")
                          for g, a, s, dropped, n, back in named[:-1]))  # fmt: skip
    if args.out is not None:
        write_csv_atomic(args.out, EVALUATE_COLUMNS, rows)
        print(args.out)


def read_run(run: Path, out: Path) -> None:
    """Per-subgoal pursuit success of an explorer run (goals.csv) and its task success (eval CSV)."""
    import pandas as pd

    goals = pd.read_csv(run / "goals.csv")
    method = run_method(run.name)
    rows: list[dict[str, object]] = []
    texts = {name: str(goal) for name, goal in SUBGOALS}
    previous = {name: 0 for name in texts}
    for step, at_step in goals.groupby("step"):
        by_goal = at_step.set_index("goal")
        for name, text in texts.items():
            pursuits = int(by_goal.loc[text, "pursuits"]) if text in by_goal.index else 0
            rate = float(by_goal.loc[text, "success_rate"]) if text in by_goal.index else float("nan")
            rows.append({"rung": method, "seed": run.name, "env_step": int(step), "subgoal": name,
                         "attempts": pursuits - previous[name], "successes": "", "success_rate": rate})  # fmt: skip
            previous[name] = pursuits
    curve = pd.read_csv(run / "eval" / f"{load_run_config(run).eval_suite}.csv")
    for step, at_step in curve.groupby("env_step"):
        rows.append({"rung": method, "seed": run.name, "env_step": int(step), "subgoal": "task", "attempts": len(at_step),
                     "successes": int(at_step["success"].sum()), "success_rate": float(at_step["success"].mean())})  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{run.name}.csv"
    path.unlink(missing_ok=True)
    write_rows(path, rows)
    print(path)


STAGES: tuple[tuple[str, dict[str, bool]], ...] = (
    ("holding red key", {"holding_red_key": True}),
    ("red door unlocked", {"red_door_unlocked": True}),
    ("red door unlocked, red key dropped", {"red_door_unlocked": True, "holding_red_key": False}),
    ("red door unlocked, holding green key", {"red_door_unlocked": True, "holding_green_key": True}),
    ("… and facing the green door", {"red_door_unlocked": True, "holding_green_key": True, "facing_green_door": True}),
    ("facing the green door", {"facing_green_door": True}),
    ("green door unlocked", {"green_door_unlocked": True}),
)
"""The states on the way to the task, as conditions on the label: how far the data ever got."""
VISIT_COLUMNS = ("run", "env_step", "replay_steps", "stage", "steps", "share")


def stage_mask(labels: np.ndarray, condition: dict[str, bool]) -> np.ndarray:
    """bool (N,): the rows of `labels` (N × propositions, in PROPS order) that satisfy a stage's condition."""
    index = {p: k for k, p in enumerate(PROPS)}
    mask = np.ones(len(labels), dtype=bool)
    for prop, value in condition.items():
        mask &= labels[:, index[prop]] == value
    return mask


def stage_visits(labels: np.ndarray) -> list[tuple[str, int]]:
    """(stage, number of rows of `labels` (N × propositions, in PROPS order) that satisfy it)."""
    return [(name, int(stage_mask(labels, condition).sum())) for name, condition in STAGES]


PURSUED_COLUMNS = ("run", "env_step", "stage", "stage_steps", "goal", "steps", "share", "reached")


def stage_goals(labels: np.ndarray, goals: np.ndarray, layout: GoalLayout, stage: str, top: int) -> list[dict[str, Any]]:
    """The `top` goals handed to the learner most often in the rows of a stage (labels (N, P) of
    the states reached, goals (N, layout.dim) multi-hot): per goal, its steps there, their share of
    the stage's steps, and how many of them reached it (R = +1: a pursuit that succeeded there)."""
    conditions = dict(STAGES)
    if stage not in conditions:
        raise ValueError(f"unknown stage {stage!r}; expected one of: {', '.join(conditions)}")
    mask = stage_mask(labels, conditions[stage])
    held, at, total = goals[mask], labels[mask], int(mask.sum())
    if not total:
        return []
    unique, inverse, counts = np.unique(held > 0.5, axis=0, return_inverse=True, return_counts=True)
    reached = goal_reward(at, held, layout)[0] > 0
    return [
        {"stage": stage, "stage_steps": total, "goal": str(layout.decode(unique[k].astype(np.float32))), "steps": int(counts[k]),
         "share": float(counts[k] / total), "reached": int(reached[inverse.reshape(-1) == k].sum())}
        for k in np.argsort(-counts, kind="stable")[:top]
    ]  # fmt: skip


def recent_rows(total: int, stored: int, last: int | None) -> np.ndarray:
    """The ring slots of the `last` transitions a replay buffer stored, oldest first (all it holds
    when None or more than it holds): transition n of `total` ever added lies at slot n % `stored`
    once the ring is full, at slot n before."""
    keep = stored if last is None else min(last, stored)
    return np.arange(total - keep, total) % stored if stored else np.zeros(0, dtype=np.int64)


def _replay_rows(run: Path, last: int | None, *fields: str) -> tuple[int, list[np.ndarray]]:
    """(transitions ever stored, the `fields` of the buffer's last `last` transitions) from RUN/checkpoint.pt."""
    import torch

    from ltlx.train.checkpoint import CHECKPOINT_NAME

    state = torch.load(run / CHECKPOINT_NAME, map_location="cpu", weights_only=True)
    data, total = state["buffer"]["data"], int(state["buffer"]["total"])
    rows = recent_rows(total, len(data["label"]), last)
    return total, [data[name].numpy()[rows] for name in fields]


def replay_pursued(run: Path, out: Path, stage: str, top: int, last: int | None = None) -> None:
    """Which edge goals the learner was handed in a stage's replay steps (RUN/checkpoint.pt), and
    how often it reached them there: whether a stage stays thin because the high level sends
    the learner elsewhere, or because the learner fails at what it is sent after. `last`: only
    the buffer's last transitions."""
    step, (labels, goals) = _replay_rows(run, last, "label", "goal")
    labels = labels.astype(bool)
    layout = GoalLayout(PROPS, GoalSpace(load_run_config(run).task_graph.goal_space))
    rows = [{"run": run.name, "env_step": step, **row} for row in stage_goals(labels, goals, layout, stage, top)]
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"pursued_{run.name}.csv"
    write_csv_atomic(path, PURSUED_COLUMNS, rows)
    print(path)
    for row in rows:
        print(f"  {row['goal']}: {row['steps']:,} of {row['stage_steps']:,} steps ({row['share']:.1%}), reached {row['reached']}")


def replay_visits(run: Path, out: Path, last: int | None = None) -> None:
    """How often the states on the way to the task occur in a run's replay buffer (the labels of
    the transitions it holds, from RUN/checkpoint.pt; `last`: only its last transitions, such as
    those since a fork): where an exploration problem shows as a stage the data never reaches,
    which no learner could then be trained on."""
    step, (labels,) = _replay_rows(run, last, "label")
    labels = labels.astype(bool)
    rows = [{"run": run.name, "env_step": step, "replay_steps": len(labels), "stage": name, "steps": n,
             "share": n / len(labels) if len(labels) else float("nan")} for name, n in stage_visits(labels)]  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"visits_{run.name}.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=VISIT_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    print(path)
    for row in rows:
        print(f"  {row['stage']}: {row['steps']:,} of {len(labels):,} replay steps")


def run_method(run: str) -> str:
    """The method of a run folder's name (EXPERIMENT__METHOD__seedK__TIME)."""
    parts = run.split("__")
    if len(parts) < 3 or not parts[2].startswith("seed"):
        raise ValueError(f"{run!r} is not a run folder name (EXPERIMENT__METHOD__seedK__TIME)")
    return parts[1]


def read_table(path: Path, columns: Sequence[str], kind: str) -> Any:
    """The CSV at `path` as a pandas DataFrame; `read_csv_rows`' ValueError ("not a KIND CSV")
    when one of `columns` is missing."""
    import pandas as pd

    read_csv_rows(path, columns, kind)
    return pd.read_csv(path)


def stages_table(paths: Sequence[Path], groups: Sequence[tuple[str, Sequence[Path]]] = ()) -> str:
    """Markdown: per stage, each method's replay share per run and its mean, and Welch's test of
    ltlx against protogoal over runs (the `visits` files of one study, one file per run). With
    `groups` ((name, files) pairs) instead of `paths`, the runs are grouped by those names (two
    settings of one method) and the first two groups are tested against each other."""
    import pandas as pd

    from ltlx.eval.stats import welch_test

    named = list(groups) or [(None, paths)]
    frames = []
    for name, files in named:
        for path in files:
            data = read_table(path, VISIT_COLUMNS, "visits")
            frames.append(data.assign(method=[name or run_method(str(r)) for r in data["run"]]))
    if not frames:
        raise ValueError("no visits files given")
    rows = pd.concat(frames, ignore_index=True)
    if rows.duplicated(["run", "stage"]).any():
        raise ValueError("a run is given twice")
    methods = [str(n) for n, _ in groups] if groups else sorted(rows["method"].unique())
    first, second = (methods[0], methods[1] if len(methods) > 1 else "") if groups else ("ltlx", "protogoal")
    lines = ["| stage | " + " | ".join(f"{m}: share of replay steps per run; mean" for m in methods) + f" | {first} − {second} (Welch) |",
             "|---|" + "---|" * len(methods) + "---|"]  # fmt: skip
    for stage, _ in STAGES:
        at_stage = rows[rows["stage"] == stage]
        shares = {m: at_stage[at_stage["method"] == m].sort_values("run")["share"].to_numpy(dtype=float) for m in methods}
        cells = [" / ".join(f"{v:.2%}" for v in shares[m]) + f"; **{shares[m].mean():.2%}**" for m in methods]
        a, b = shares.get(first, np.array([])), shares.get(second, np.array([]))
        if len(a) >= 2 and len(b) >= 2:
            test = welch_test(a, b)
            verdict = f"{test.difference:+.2%}, t = {test.t:.2f}, p = {test.p_value:.3g}, Hedges' g = {test.hedges_g:.2f}"
        else:
            verdict = "fewer than two runs on a side: no test"
        lines.append(f"| {stage} | " + " | ".join(cells) + f" | {verdict} |")
    return "\n".join(lines) + "\n"


def rungs_table(paths: Sequence[Path], up_to: int | None = None) -> str:
    """Markdown: the oracle rung's files side by side, one row per file and subgoal: successes /
    attempts at each evaluation point (to the nearest thousand env steps) and summed over them
    (task: episodes solved of those run), up to env step `up_to` where given, so runs stopped at
    different budgets compare at one."""
    frames = []
    for path in paths:
        data = read_table(path, COLUMNS, "oracle-rung")
        # An evaluation lands a few env steps past its point (the vector env steps all its
        # sub-envs at once), so points are compared at the nearest thousand.
        data = data.assign(env_step=(data["env_step"] / 1000).round().astype(int) * 1000)
        frames.append(data if up_to is None else data[data["env_step"] <= up_to])
    if not frames:
        raise ValueError("no oracle-rung files given")
    steps = sorted({int(s) for f in frames for s in f["env_step"]})
    head = " | ".join(f"{s // 1000}k" for s in steps)
    lines = [f"| rung, seed | subgoal | {head} | over the points |", "|---|---|" + "---:|" * (len(steps) + 1)]
    for path, data in zip(paths, frames, strict=True):
        for (rung, seed), of_run in data.groupby(["rung", "seed"], sort=False):
            for subgoal in [g for g, _ in SUBGOALS] + ["task"]:
                rows = of_run[of_run["subgoal"] == subgoal].set_index("env_step")
                cells = [
                    f"{int(rows.at[s, 'successes'])}/{int(rows.at[s, 'attempts'])}" if s in rows.index and rows.at[s, "attempts"] else "–"
                    for s in steps
                ]
                a, k = int(rows["attempts"].sum()), int(rows["successes"].sum())
                total = f"{k}/{a} ({k / a:.0%})" if a else "–"
                lines.append(f"| {rung}, {seed} | {subgoal} | " + " | ".join(cells) + f" | {total} |")
    return "\n".join(lines) + "\n"


GUARD_COLUMNS = ("run", "env_step", "eval_epsilon", "subgoal", "attempts", "successes", "steps", "revisits", "loop_guard")


def guards_table(paths: Sequence[Path]) -> str:
    """Markdown: `evaluate` files of checkpoints evaluated with and without the loop guard, one row
    per run, guard setting and subgoal: successes / attempts at each checkpoint's env step (to the
    nearest thousand) and over them, and the share of the subgoal's steps that revisited a pose."""
    import pandas as pd

    data = pd.concat([read_table(path, GUARD_COLUMNS, "ladder evaluation") for path in paths], ignore_index=True)
    data = data.assign(env_step=(data["env_step"] / 1000).round().astype(int) * 1000)
    steps = sorted({int(s) for s in data["env_step"]})
    head = " | ".join(f"{s // 1000}k" for s in steps)
    lines = [f"| run, loop guard, ε | subgoal | {head} | over the points | revisiting steps |", "|---|---|" + "---:|" * (len(steps) + 2)]
    for (run, guard, eps), of_run in data.groupby(["run", "loop_guard", "eval_epsilon"], sort=True):
        for subgoal in [g for g, _ in SUBGOALS] + ["task"]:
            rows = of_run[of_run["subgoal"] == subgoal].set_index("env_step")
            cells = [f"{int(rows.at[s, 'successes'])}/{int(rows.at[s, 'attempts'])}" if s in rows.index and rows.at[s, "attempts"] else "–"
                     for s in steps]  # fmt: skip
            a, k = int(rows["attempts"].sum()), int(rows["successes"].sum())
            n, back = int(rows["steps"].sum()), int(rows["revisits"].sum())
            revisiting = f"{back / n:.0%}" if n and subgoal != "task" else "–"
            lines.append(f"| {run}, {'on' if guard else 'off'}, {eps:g} | {subgoal} | " + " | ".join(cells)
                         + f" | {f'{k}/{a} ({k / a:.0%})' if a else '–'} | {revisiting} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def _positive_int(text: str) -> int:
    """An argparse type: a whole number of at least 1 (a count of transitions)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {value}")
    return value


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="rung", required=True)
    oracle = sub.add_parser("oracle", help="train and evaluate rung (a): the learner with the oracle's subgoals")
    oracle.add_argument("--steps", type=int, default=300_000)
    oracle.add_argument("--seed", type=int, default=0)
    oracle.add_argument("--eval-every", type=int, default=25_000)
    oracle.add_argument("--episodes", type=int, default=40, help="greedy ladder episodes per evaluation")
    oracle.add_argument("--out", type=Path, default=Path("results/minigrid_ladder"))
    oracle.add_argument("--set", action="append", default=[], help="override of the `minigrid` experiment, e.g. agent.replay.n_step=5")
    oracle.add_argument("--variant", default="", help="name of the variant (the output is OUT/oracle-VARIANT_seedK.csv)")
    oracle.add_argument("--eval-epsilon", type=float, default=0.0, help="evaluation ε: a uniform action instead of the greedy one this often")
    oracle.add_argument("--layout", choices=("random", "reference"), default="random",
                        help="random: a layout drawn per episode (the minigrid-unlock setting); reference: the paper's single layout")  # fmt: skip
    oracle.add_argument("--observation", choices=("symbolic", "roles", "full"), default="symbolic",
                        help="symbolic: the agent's 7x7 view; roles: that view and a map per proposition (with "
                             "--set agent.dqn.goal_inputs=propositions); full: the whole grid (the variant name then says so)")  # fmt: skip
    oracle.add_argument("--subgoals", choices=tuple(SUBGOAL_SETS), default="bare",
                        help="bare: each subgoal a reach goal alone; held: each door's goal also keeps its key in hand "
                             "(the variant name then says so)")  # fmt: skip
    oracle.add_argument("--history", type=int, default=1,
                        help="the learner sees the last K distinct observations, newest first (env.kwargs.history; the variant name then says histK)")  # fmt: skip
    check = sub.add_parser("evaluate", help="rung (a)'s evaluation of a saved checkpoint at several evaluation ε")
    check.add_argument("--run", type=Path, required=True,
                       help="the oracle rung's run folder (OUT/oracle_seedK_run) or an explorer run folder (its policy.pt's learner)")  # fmt: skip
    check.add_argument("--out", type=Path, help="CSV to write the per-subgoal table to")
    check.add_argument("--self-loop-guard", action=argparse.BooleanOptionalAction, default=None,
                       help="act with agent.dqn.self_loop_guard on (or off) whatever the learner was trained with")  # fmt: skip
    check.add_argument("--eval-epsilon", type=float, nargs="+", default=[0.0])
    check.add_argument("--episodes", type=int, default=40)
    check.add_argument("--set", action="append", default=[], help="the overrides the rung was trained with")
    check.add_argument("--layout", choices=("random", "reference"), default="random", help="the layout setting the rung was trained with")
    check.add_argument("--observation", choices=("symbolic", "roles", "full"), default="symbolic", help="the observation the rung was trained with")
    check.add_argument("--subgoals", choices=tuple(SUBGOAL_SETS), default="bare", help="the subgoals to hand the learner")
    check.add_argument("--history", type=int, default=1, help="the observation history the rung was trained with")
    check.add_argument("--loop-guard", action=argparse.BooleanOptionalAction, default=None,
                       help="act with agent.dqn.loop_guard on (or off) whatever the learner was trained with")  # fmt: skip
    check.add_argument("--eval-floor", type=float, help="draw the evaluation ε's random actions among those valued above this "
                       "(e.g. -0.5: none predicted to break a held subgoal); default: uniform")  # fmt: skip
    runs = sub.add_parser("runs", help="rungs (b) and (c): per-subgoal tables of explorer run folders")
    runs.add_argument("--runs", type=Path, nargs="+", required=True)
    runs.add_argument("--out", type=Path, default=Path("results/minigrid_ladder"))
    visits = sub.add_parser("visits", help="how often each stage on the way to the task occurs in runs' replay buffers")
    visits.add_argument("--runs", type=Path, nargs="+", required=True, help="run folders with a checkpoint.pt (any rung)")
    visits.add_argument("--out", type=Path, default=Path("results/minigrid_ladder"))
    visits.add_argument("--last", type=_positive_int, help="only the buffer's last N transitions (e.g. those since a fork); default: all it holds")
    pursued = sub.add_parser("pursued", help="which edge goals the learner was handed in a stage's replay steps, and how often reached")
    pursued.add_argument("--runs", type=Path, nargs="+", required=True, help="run folders with a checkpoint.pt (any rung)")
    pursued.add_argument("--stage", default="red door unlocked", choices=[name for name, _ in STAGES])
    pursued.add_argument("--top", type=int, default=12, help="the most frequent goals kept per run")
    pursued.add_argument("--out", type=Path, default=Path("results/minigrid_ladder"))
    pursued.add_argument("--last", type=_positive_int, help="only the buffer's last N transitions; default: all it holds")
    stages = sub.add_parser("stages", help="the visits files of a study over seeds, per method, with Welch's test")
    stages.add_argument("files", type=Path, nargs="*", help="visits_RUN.csv files, one per run, grouped by method")
    stages.add_argument("--group", nargs="+", action="append", default=[], metavar=("NAME", "FILE"),
                        help="NAME FILE...: runs of one setting, instead of by method; the first two groups are tested")  # fmt: skip
    stages.add_argument("--out", type=Path, help="also write the Markdown table here")
    table = sub.add_parser("rungs", help="the oracle rung's CSVs side by side, per subgoal and evaluation point")
    table.add_argument("files", type=Path, nargs="+", help="oracle-VARIANT_seedK.csv files")
    table.add_argument("--up-to", type=int, help="only evaluation points up to this env step")
    table.add_argument("--out", type=Path, help="also write the Markdown table here")
    guards = sub.add_parser("guards", help="evaluate files with and without the loop guard side by side, per subgoal and checkpoint")
    guards.add_argument("files", type=Path, nargs="+", help="CSVs written by evaluate --out")
    guards.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = parser.parse_args(argv)
    if args.rung == "guards":
        return emit_report(lambda: guards_table(args.files), args.out)
    if args.rung == "rungs":
        return emit_report(lambda: rungs_table(args.files, args.up_to), args.out)
    if args.rung == "stages":
        groups = [(g[0], [Path(f) for f in g[1:]]) for g in args.group]
        if groups and (args.files or any(not files for _, files in groups)):
            parser.error("give visits files either by method or in --group NAME FILE... (each with files), not both")
        return emit_report(lambda: stages_table(args.files, groups), args.out)
    if args.rung == "oracle":
        train_oracle_rung(args)
    elif args.rung == "evaluate":
        evaluate_checkpoint(args)
    elif args.rung == "visits":
        for run in args.runs:
            replay_visits(run, args.out, args.last)
    elif args.rung == "pursued":
        for run in args.runs:
            replay_pursued(run, args.out, args.stage, args.top, args.last)
    else:
        for run in args.runs:
            read_run(run, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
