"""Where a run's exploration time went: the goals it collected its replay buffer under.

    python3 benchmarks/replay_goals.py --runs RUN [RUN ...] [--top 15] [--out results/...] [--from LITERAL ...]
    python3 benchmarks/replay_goals.py --summarise CSV [CSV ...] --literal red_door_unlocked

For each run folder with a `checkpoint.pt` (any method that trains on the segment replay buffer:
ltlx, Proto-goal RL, GCRL-LTL), every stored goal segment is counted under the goal it was
collected with (the goal the low-level policy was handed, before hindsight relabelling), with
its length and whether it was reached (R scored +1 before any −1, the explorer's own
pursuit outcome, `segment_outcomes`). The table says which goals the
high level spent the run's steps on and how often they were achieved, e.g. how much practice a
frontier goal got against the mastered ones around it.

With a per-goal ε schedule (`agent.dqn.eps_per_goal`), the learner's ε clocks are summarised too:
how many there are and how many distinct reach parts they cover, and the share of exploring
steps taken while a goal's clock was under `eps_decay_steps` (ε not yet at its floor).

`--from LITERAL …` counts only the segments begun in a state where every given literal held
(`red_door_unlocked`, `!holding_red_key`): what the high level has the learner practise once it
stands past a frontier, where the next stage's data has to come from. The CSV is then named
`replay_goals_RUN_from_LITERALS.csv` and its shares are of the steps so begun.

Writes OUT/replay_goals_RUN.csv (run, env_step, goal, segments, steps, share, success_rate,
mean_length) and prints the top goals by steps.

`--summarise` reads such CSVs back and prints, for the goals whose reach part names `--literal`:
all of them, the literal alone, the conjunctions with other reach literals, and the literal alone
under maintain literals — how many goals, their share of the steps, and their success over their
segments: how much of the practice of one target the high level split into variants.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

COLUMNS = ("run", "env_step", "goal", "segments", "steps", "share", "success_rate", "mean_length")


def parse_literal(text: str, propositions: tuple[str, ...]) -> tuple[int, bool]:
    """(proposition index, value) of `p` or `!p`."""
    name, value = (text[1:], False) if text.startswith("!") else (text, True)
    if name not in propositions:
        raise SystemExit(f"--from: unknown proposition {name!r} (known: {', '.join(propositions)})")
    return propositions.index(name), value


def segment_goals(data: dict[str, np.ndarray], layout: Any, begun_in: tuple[tuple[int, bool], ...] = ()) -> list[dict[str, Any]]:
    """Per collected goal of a replay buffer's stored segments (`data`: the buffer's state_dict
    columns as arrays, in storage order and not yet wrapped): segments, steps, successes.
    begun_in: (proposition index, value) literals that held where a counted segment began
    (its first transition's `start_label`); empty: every segment."""
    from ltlx.explorer.goal_stats import segment_outcomes

    total = len(data["goal"])
    seg_start, seg_end = data["seg_start"], data["seg_end"]
    starts = np.flatnonzero(seg_start == np.arange(total))
    for index, value in begun_in:
        starts = starts[data["start_label"][starts, index] == value]
    stats: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    for i in starts:
        length = int(seg_end[i] - seg_start[i])
        if i + length > total:  # the segment's end was overwritten or not stored
            continue
        goal = layout.decode(data["goal"][i])
        (reached,) = segment_outcomes(data["label"][i : i + length], [goal], layout)
        entry = stats[str(goal)]
        entry[0] += 1
        entry[1] += length
        entry[2] += int(reached)
    steps = sum(e[1] for e in stats.values())
    rows = [
        {"goal": g, "segments": n, "steps": s, "share": s / steps if steps else float("nan"), "success_rate": k / n,
         "mean_length": s / n}
        for g, (n, s, k) in stats.items()
    ]  # fmt: skip
    return sorted(rows, key=lambda r: -r["steps"])


def clock_summary(goal_steps: dict[str, Any], layout: Any, dqn: Any) -> dict[str, float]:
    """The per-goal ε clocks of a DQN checkpoint: how many, over how many reach parts, the share of
    the exploring steps they counted that were taken before their clock reached
    `dqn.eps_decay_steps` (ε above its floor), and the mean ε of those steps (`dqn`: the run's
    DQNConfig): how much of training was uniform random actions."""
    from ltlx.agents.dqn import epsilons_at

    goals, steps = np.asarray(goal_steps["goals"]), np.asarray(goal_steps["steps"], dtype=np.int64)
    reach_parts = {layout.decode(g).reach for g in goals}
    # a clock at n has taken its steps at ε(0), ..., ε(n − 1); past the decay ε is the floor
    capped = np.minimum(steps, dqn.eps_decay_steps)
    early = capped.sum()
    epsilon_sum = sum(float(epsilons_at(np.arange(n), dqn).sum()) for n in capped.tolist()) + float((steps - capped).sum()) * dqn.eps_end
    total = int(steps.sum())
    return {"clocks": len(steps), "reach_parts": len(reach_parts), "steps": total,
            "share_before_floor": float(early / total) if total else float("nan"),
            "mean_epsilon": epsilon_sum / total if total else float("nan")}  # fmt: skip


def reach_literals(goal: str) -> list[str]:
    """The reach literals of a goal as `Goal.__str__` writes it ("reach(a & !b) ∧ maintain(c)")."""
    for part in goal.split(" ∧ "):
        if part.startswith("reach(") and part.endswith(")"):
            return part[len("reach(") : -1].split(" & ")
    return []


def literal_summary(rows: list[dict[str, Any]], literal: str) -> dict[str, dict[str, float]]:
    """Of the goals whose reach part names `literal` (rows as `segment_goals` gives them, or read
    back from its CSV): "all", "alone" (reach(literal) and nothing else), "conjunctions" (with
    other reach literals) and "constrained" (reach(literal) with maintain literals), each with
    its number of goals, share of all steps and success over its segments."""
    total = sum(float(r["steps"]) for r in rows)
    kinds: dict[str, list[dict[str, Any]]] = {"all": [], "alone": [], "conjunctions": [], "constrained": []}
    for r in rows:
        reach = reach_literals(r["goal"])
        if literal not in reach:
            continue
        kinds["all"].append(r)
        if len(reach) > 1:
            kinds["conjunctions"].append(r)
        elif " ∧ maintain(" in r["goal"]:
            kinds["constrained"].append(r)
        else:
            kinds["alone"].append(r)
    out = {}
    for kind, chosen in kinds.items():
        segments = sum(int(r["segments"]) for r in chosen)
        reached = sum(float(r["success_rate"]) * int(r["segments"]) for r in chosen)
        out[kind] = {"goals": len(chosen), "share": sum(float(r["steps"]) for r in chosen) / total if total else float("nan"),
                     "segments": segments, "success": reached / segments if segments else float("nan")}  # fmt: skip
    return out


def summarise(paths: list[Path], literal: str) -> None:
    for path in paths:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        print(f"{path.name}: {len(rows)} collected goals; with {literal} in the reach part:")
        for kind, s in literal_summary(rows, literal).items():
            print(f"  {kind:13s} {s['goals']:4d} goals  share {s['share']:6.1%}  success {s['success']:6.1%} of {s['segments']} segments")


def read_run(run: Path, out: Path | None, top: int, begun_in: tuple[str, ...] = ()) -> None:
    import torch

    from ltlx.config.run_dir import load_run_config
    from ltlx.envs.catalog import ENVS
    from ltlx.taskgraph.goals import GoalLayout
    from ltlx.train.checkpoint import CHECKPOINT_NAME

    config = load_run_config(run)
    layout = GoalLayout(ENVS[config.env.name].propositions, config.task_graph.goal_space)
    state = torch.load(run / CHECKPOINT_NAME, map_location="cpu", weights_only=True)
    buffer = state["buffer"]
    if int(buffer["total"]) > len(buffer["data"]["goal"]):
        raise SystemExit(f"{run}: the replay buffer has wrapped; this count needs the segments in storage order")
    data = {k: v.numpy() for k, v in buffer["data"].items() if k in ("goal", "label", "start_label", "seg_start", "seg_end")}
    literals = tuple(parse_literal(t, layout.propositions) for t in begun_in)
    rows = segment_goals(data, layout, literals)
    step = int(buffer["total"])
    where = f" begun where {' & '.join(begun_in)} held" if begun_in else ""
    print(f"{run.name}: {len(rows)} collected goals over {sum(r['steps'] for r in rows):,} stored steps{where}")
    for r in rows[:top]:
        print(f"  {r['share']:6.1%}  {r['segments']:5d} segments  success {r['success_rate']:.2f}  mean {r['mean_length']:5.1f} steps  {r['goal']}")
    clocks = state["agent"].get("goal_steps")
    if clocks is not None:
        summary = clock_summary(clocks, layout, config.agent.dqn)
        print(f"  ε clocks: {summary['clocks']} over {summary['reach_parts']} reach parts; "
              f"{summary['share_before_floor']:.0%} of their {summary['steps']:,} steps before the clock reached its floor, "
              f"at a mean ε of {summary['mean_epsilon']:.2f}")  # fmt: skip
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        suffix = "_from_" + "_".join(t.replace("!", "not_") for t in begun_in) if begun_in else ""
        path = out / f"replay_goals_{run.name}{suffix}.csv"
        tmp = path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            writer.writeheader()
            writer.writerows({"run": run.name, "env_step": step, **r} for r in rows)
        tmp.replace(path)
        print(path)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--runs", type=Path, nargs="+", help="run folders with a checkpoint.pt")
    source.add_argument("--summarise", type=Path, nargs="+", metavar="CSV", help="replay_goals CSVs to summarise for --literal")
    parser.add_argument("--literal", default=None, help="with --summarise: the reach literal, e.g. red_door_unlocked")
    parser.add_argument("--from", dest="begun_in", nargs="+", default=(), metavar="LITERAL",
                        help="with --runs: count only segments begun where these literals held (p or !p)")
    parser.add_argument("--top", type=int, default=15, help="goals printed per run")
    parser.add_argument("--out", type=Path, default=None, help="folder for the CSVs (none: print only)")
    args = parser.parse_args(argv)
    if args.summarise:
        if not args.literal:
            parser.error("--summarise needs --literal")
        summarise(args.summarise, args.literal)
        return 0
    for run in args.runs:
        read_run(run, args.out, args.top, tuple(args.begun_in))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
