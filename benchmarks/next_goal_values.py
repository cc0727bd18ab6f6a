"""What a learner that reads the next goal (`agent.sac.next_goal_share`) values along one episode.

Plays one infinite-horizon ZoneEnv episode with a trained run's task policy and writes, every
`--every` steps, the goal the policy pursues and the next one it is handed, the critic's values
V(s, g) (the goal alone), V(s, g, g') (the pair it acts on) and V(s, g') (the next goal from
here), and the action. The pair's value is the worth of doing both legs in turn, about the
product of the two single ones, so against it the actor's entropy term weighs as many times more
(BENCHMARKS.md "Legs that arrive ready for the next").

    python3 benchmarks/next_goal_values.py --run RUN --formula "GF blue & GF green" \\
        --layout-seed 2009863176 --env zones-deepltl --out values.csv
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from ltlx.envs.vector import make_vector_env
from ltlx.explorer.policy import load_task_policy
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.compile import compile_formula


def trace(run: Path, formula: str, layout_seed: int, env_name: str, steps: int, every: int) -> pd.DataFrame:
    policy = load_task_policy(run)
    agent, layout = policy.agent, policy.layout
    if not agent.reads_next_goal:
        raise SystemExit(f"error: {run} was trained without next goals (agent.sac.next_goal_share 0)")
    env = make_vector_env(env_name, 1)
    codec = LabelCodec(layout.propositions)
    obs, info = env.reset(seed=[layout_seed])
    labels = codec.matrix(info["label"], 1)
    policy.reset(0, compile_formula(formula, layout.space, propositions=layout.propositions, infinite=True), obs[0], labels[0])
    rows = []
    for t in range(steps):
        action = policy.act(obs, labels)
        sub = policy.envs[0]
        if t % every == 0:
            goal = sub.goal_vec[None]
            nxt = sub.next_vec
            pair = float(agent.value(obs, goal, nxt[None])[0]) if nxt is not None else float("nan")
            alone_next = float(agent.value(obs, nxt[None])[0]) if nxt is not None else float("nan")
            rows.append({
                "step": t, "goal": str(layout.decode(sub.goal_vec)), "next_goal": "" if nxt is None else str(layout.decode(nxt)),
                "v_goal": float(agent.value(obs, goal)[0]), "v_pair": pair, "v_next": alone_next,
                "thrust": float(action[0, 0]), "turn": float(action[0, 1]), "visits": sub.pursuit.visits,
            })  # fmt: skip
        obs, _, terminated, truncated, info = env.step(action)
        labels = codec.matrix(info["label"], 1)
        if terminated[0] or truncated[0]:
            break
    env.close()
    return pd.DataFrame(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, required=True, help="a trained run folder (its policy.pt)")
    parser.add_argument("--formula", required=True, help="an infinite-horizon formula over the env's propositions")
    parser.add_argument("--layout-seed", type=int, required=True, help="the env's layout seed")
    parser.add_argument("--env", default="zones-deepltl", help="the env (default zones-deepltl)")
    parser.add_argument("--steps", type=int, default=400, help="env steps to play (default 400)")
    parser.add_argument("--every", type=int, default=10, help="write a row every this many steps (default 10)")
    parser.add_argument("--out", type=Path, help="also write the rows to this CSV")
    args = parser.parse_args(argv)
    if args.steps < 1 or args.every < 1:
        print("error: --steps and --every must be >= 1", file=sys.stderr)
        return 2
    rows = trace(args.run, args.formula, args.layout_seed, args.env, args.steps, args.every)
    paired = rows[rows["next_goal"] != ""]
    print(rows.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if len(paired):
        print(f"rows with a next goal: {len(paired)} of {len(rows)}; median V(s, g) {paired['v_goal'].median():.3f}, "
              f"V(s, g, g') {paired['v_pair'].median():.3f}, V(s, g') {paired['v_next'].median():.3f}; "
              f"mean thrust {paired['thrust'].mean():.3f}, {np.mean(paired['thrust'] < 0):.0%} of the rows backwards")  # fmt: skip
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rows.to_csv(args.out, index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
