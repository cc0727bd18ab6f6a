"""Benchmark: goal-conditioned SAC + HER on ltlx/Zones-v0 with single-edge goals.

The defaults are ltlx's ZoneEnv recipe (README "Low-level learner"): pink exploration noise
(β = 1), 10-step returns, no entropy term in the critic's target, a fixed α of 0.0003, 0.25
updates per env step;
`--noise-beta -1 --n-step 1 --backup-entropy --alpha 0.01 --updates-per-step 0.125` is the plain SAC + HER
that did not learn (results/lowlevel_zones/white_noise_1step/).

Goals are reach(X) ∧ maintain(!Y) for colours X ≠ Y (SingleEdgeGoalSampler). Every
`--eval-every` env steps the greedy policy is evaluated on 100 fixed (layout, goal) pairs; the
curve (success and violation rate against env steps, training throughput) is written to
`<out>/curve.csv` and `<out>/curve.png`.

    nohup python3 benchmarks/lowlevel_zones.py > results/lowlevel_zones/run.log 2>&1 &
    python3 benchmarks/lowlevel_zones.py --resume          # continue a killed run
    python3 benchmarks/lowlevel_zones.py --plot-only       # redraw the PNG from the metrics
"""

from __future__ import annotations

import argparse
import functools
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd

import ltlx.envs.registry  # noqa: F401  (registers the env ids)
from ltlx.agents.config import SACConfig
from ltlx.agents.goal_samplers import SingleEdgeGoalSampler
from ltlx.agents.sac import make_sac
from ltlx.buffers.config import ReplayConfig
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.schema import AgentConfig
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.taskgraph.goals import GoalLayout, GoalSpace, goal_reward
from ltlx.train.lowlevel import METRICS_NAME, LowLevelConfig, train_lowlevel
from ltlx.train.seeding import seed_everything


def _make_env(num_envs: int) -> gym.vector.VectorEnv:
    return make_vector_env("zones", num_envs)


def _plot(metrics: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    df = pd.read_csv(metrics)
    curve = df[["step", "eval/success_rate", "eval/violation_rate", "eval/mean_steps", "time/train_s", "time/train_steps_per_s"]]
    curve.to_csv(out / "curve.csv", index=False)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(curve["step"], curve["eval/success_rate"], marker="o", label="success")
    ax.plot(curve["step"], curve["eval/violation_rate"], marker="x", label="violation")
    ax.axhline(0.9, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("env steps")
    ax.set_ylabel("rate over 100 fixed (layout, goal) pairs")
    ax.set_ylim(0, 1)
    ax.set_title("SAC+HER on ltlx/Zones-v0, reach(X) ∧ maintain(¬Y)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "curve.png", dpi=120)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=500_000)
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--eval-every", type=int, default=50_000)
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--eval-max-steps", type=int, default=500)
    p.add_argument("--goal-timeout", type=int, default=500)
    p.add_argument("--updates-per-step", type=float, default=0.25)
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--alpha", type=float, default=0.0003, help="fixed SAC entropy temperature")
    p.add_argument("--autotune-alpha", action="store_true", help="learn alpha instead (collapsed exploration in our runs)")
    p.add_argument(
        "--window-maintain", action="store_true",
        help="hindsight maintain literals must hold over the whole window (ReplayConfig.hindsight_violations=False)",
    )
    p.add_argument(
        "--noise-beta", type=float, default=1.0,
        help="colored exploration noise 1/f^beta (1 pink, 2 red); a negative value means SAC's own white noise",
    )
    p.add_argument("--n-step", type=int, default=10, help="n-step returns (1: one-step TD targets)")
    p.add_argument(
        "--backup-entropy", action="store_true",
        help="standard soft targets with -alpha log pi (pays the agent for not ending goals; see SACConfig)",
    )
    p.add_argument("--hidden", type=int, nargs="+", default=[256, 256])
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", default="cpu")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", type=Path, default=Path("results/lowlevel_zones"))
    p.add_argument("--resume", action="store_true")
    p.add_argument("--plot-only", action="store_true")
    args = p.parse_args()
    run_dir = args.out / "run"
    if args.plot_only:
        _plot(run_dir / METRICS_NAME, args.out)
        return

    learner = AgentConfig(
        batch_size=args.batch_size, learning_starts=5_000, updates_per_step=args.updates_per_step, num_threads=args.threads,
        action_noise_beta=args.noise_beta if args.noise_beta >= 0 else None,
    )
    cfg = LowLevelConfig(
        total_steps=args.steps, seed=args.seed, learner=learner, goal_timeout=args.goal_timeout, eval_every=args.eval_every,
        eval_episodes=args.eval_episodes, eval_max_steps=args.eval_max_steps, checkpoint_every=args.eval_every, save_buffer=True,
    )
    seed_everything(cfg.seed)
    layout = GoalLayout(ENVS["zones"].propositions, GoalSpace.REACH_MAINTAIN_NEG)
    env, eval_env = _make_env(args.num_envs), _make_env(args.num_envs)
    obs_dim = int(np.prod(env.single_observation_space.shape))
    obs_scale = ENVS["zones"].observation_scale(obs_dim)  # the accelerometer times 0.1, inside the networks
    agent = make_sac(obs_dim, layout.dim, 2, obs_scale=obs_scale, config=SACConfig(gamma=args.gamma, init_alpha=args.alpha, autotune_alpha=args.autotune_alpha, backup_entropy=args.backup_entropy, hidden=tuple(args.hidden)), device=args.device)
    buffer = SegmentReplayBuffer(
        obs_shape=(obs_dim,), obs_dtype=np.float32, action_shape=(2,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(capacity=args.steps, hindsight_violations=not args.window_maintain, n_step=args.n_step),
        gamma=args.gamma,
    )
    start = time.time()
    printed = [0]  # the last 10k-step mark reported

    def progress(step: int, status: Callable[[], Mapping[str, float]]) -> None:
        if step // 10_000 > printed[0]:
            printed[0] = step // 10_000
            print(f"step {step:>7}  wall {time.time() - start:7.0f}s  last eval success {status()['success']:.2f}", flush=True)

    train_lowlevel(
        env, agent, buffer, SingleEdgeGoalSampler(layout), cfg,
        run_dir=run_dir, eval_env=eval_env, resume=args.resume, progress=progress,
    )
    _plot(run_dir / METRICS_NAME, args.out)


if __name__ == "__main__":
    main()
