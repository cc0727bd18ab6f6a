"""Inspect a ZoneEnv low-level checkpoint: how the greedy policy fails and how noisy the behaviour was.

Reads `checkpoint.pt` of a `benchmarks/lowlevel_zones.py` run (networks and replay buffer), then

1. replays the greedy policy on the benchmark's first `--episodes` fixed (layout, goal) pairs and
   sorts every failure: *parked* (mean speed < 0.2 m/s: the robot has stopped), *violation* or
   *moving* (still driving when the step cap came);
2. reports, on `--samples` stored transitions, the actor's standard deviation (pre-tanh) and how
   often the greedy action falls in the actuators' dead zones (|a0| < 0.05 gives less than full
   thrust, |a1| ≤ 0.05 gives no mean turn rate with the XML's Euler integrator; zoneenv.md §1.5).

    python3 benchmarks/lowlevel_zones_inspect.py results/lowlevel_zones/run/checkpoint.pt
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import numpy as np
import torch

import ltlx.envs.registry  # noqa: F401  (registers the env ids)
from ltlx.agents.config import SACConfig
from ltlx.agents.goal_samplers import SingleEdgeGoalSampler
from ltlx.agents.sac import make_sac
from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.goals import GoalLayout, GoalSpace, goal_reward
from ltlx.train.checkpoint import load_checkpoint
from ltlx.envs.vector import make_vector_env
from ltlx.ltl.labels import LabelCodec
from ltlx.train.lowlevel import evaluation_pairs, final_transition

VELOCIMETER = slice(9, 11)  # body-frame x, y velocity (envs/zones/sensors.py observation layout)
PARKED_SPEED = 0.2
DEAD_ZONE = 0.05


def _agent(checkpoint: dict, hidden: tuple[int, ...]):  # noqa: ANN202
    cfg = SACConfig(autotune_alpha=checkpoint["agent"]["alpha_opt"] is not None, hidden=hidden)
    agent = make_sac(76, GoalLayout(ENVS["zones"].propositions, GoalSpace.REACH_MAINTAIN_NEG).dim, 2, cfg)
    agent.load_state_dict(checkpoint["agent"])
    return agent


def failures(agent, episodes: int, max_steps: int, eval_seed: int = 1_000_000) -> dict[str, int]:  # noqa: ANN001
    """Outcome counts of the greedy policy on the first `episodes` benchmark pairs (as `train.lowlevel.evaluate` draws them)."""
    layout = GoalLayout(ENVS["zones"].propositions, GoalSpace.REACH_MAINTAIN_NEG)
    reward_fn = functools.partial(goal_reward, layout=layout)
    sampler = SingleEdgeGoalSampler(layout)
    num_envs = 8
    env = make_vector_env("zones", num_envs)
    codec = LabelCodec(layout.propositions)
    counts = {"success": 0, "violation": 0, "parked": 0, "moving": 0}
    for start in range(0, episodes, num_envs):
        n = min(num_envs, episodes - start)
        obs, goals = evaluation_pairs(env, sampler, layout, eval_seed, start)
        active = np.arange(num_envs) < n
        outcome = np.zeros(num_envs)
        speed_sum, steps = np.zeros(num_envs), np.zeros(num_envs)
        for _ in range(max_steps):
            obs, _, terminated, truncated, info = env.step(agent.act(obs, goals, explore=False, step=0))
            done = terminated | truncated
            _, reached = final_transition(env.metadata["autoreset_mode"], obs, codec.matrix(info["label"], num_envs), done, info, codec)
            reward, goal_done = reward_fn(reached, goals)
            speed_sum[active] += np.linalg.norm(obs[active, VELOCIMETER], axis=1)
            steps[active] += 1
            outcome[active & goal_done] = reward[active & goal_done]
            active &= ~(goal_done | done)
            if not active.any():
                break
        for i in range(n):
            if outcome[i] > 0:
                counts["success"] += 1
            elif outcome[i] < 0:
                counts["violation"] += 1
            else:
                counts["parked" if speed_sum[i] / steps[i] < PARKED_SPEED else "moving"] += 1
    return counts


@torch.no_grad()
def behaviour_noise(agent, buffer: dict, samples: int, seed: int = 0) -> dict[str, np.ndarray]:  # noqa: ANN001
    """Actor std (pre-tanh) quantiles and greedy dead-zone shares on stored (obs, goal) pairs."""
    data = buffer["data"]
    idx = torch.from_numpy(np.random.default_rng(seed).integers(0, data["obs"].shape[0], samples))
    obs, goal = data["obs"][idx].float(), data["goal"][idx].float()
    actor = agent.actor
    h = torch.relu(actor.body(torch.cat([actor.encoder(obs), goal], dim=-1)))
    lo, hi = actor.log_std_bounds
    std = (lo + 0.5 * (hi - lo) * (torch.tanh(actor.log_std(h)) + 1.0)).exp().numpy()
    greedy = torch.tanh(actor.mean(h)).abs().numpy()
    return {
        "std_quantiles_10_50_90": np.quantile(std, [0.1, 0.5, 0.9], axis=0).T,
        "greedy_in_dead_zone": (greedy < DEAD_ZONE).mean(axis=0),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--max-steps", type=int, default=500)
    p.add_argument("--samples", type=int, default=4000)
    p.add_argument("--hidden", type=int, nargs="+", default=[256, 256])
    args = p.parse_args()
    torch.set_num_threads(1)
    ckpt = load_checkpoint(args.checkpoint)
    agent = _agent(ckpt, tuple(args.hidden))
    print(f"checkpoint at env step {ckpt['loop']['step']}")
    counts = failures(agent, args.episodes, args.max_steps)
    print("greedy outcomes on the benchmark pairs:", ", ".join(f"{k} {v}" for k, v in counts.items()))
    if "buffer" in ckpt:
        noise = behaviour_noise(agent, ckpt["buffer"], args.samples)
        for dim, name in enumerate(("thrust a0", "turn a1")):
            q = noise["std_quantiles_10_50_90"][dim]
            print(f"{name}: actor std (pre-tanh) 10/50/90 % = {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f}; "
                  f"greedy |a| < {DEAD_ZONE} on {noise['greedy_in_dead_zone'][dim]:.0%} of stored states")  # fmt: skip


if __name__ == "__main__":
    main()
