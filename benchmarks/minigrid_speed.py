"""Steps per second of `ltlx/MiniGrid-TwoKeysTwoDoors-v0` next to MiniGrid's DoorKey-8x8, and the
distribution of optimal solution lengths from the scripted solver.

Both envs run in the same process, through `gym.make`, with uniform-random actions over their
`Discrete(7)` and a reset whenever an episode ends, so the ratio ltlx / DoorKey shows what the
labels, the Backward action and the layout cost. Symbolic = the 7×7×3 encoding (DoorKey through
`ImgObsWrapper`); RGB = the agent-view image at 8 px per cell (DoorKey through
`RGBImgPartialObsWrapper` + `ImgObsWrapper`).

    PYTHONPATH=. python3 benchmarks/minigrid_speed.py                      # the BENCHMARKS.md figures
    PYTHONPATH=. python3 benchmarks/minigrid_speed.py --solver-seeds 100   # quicker
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import minigrid  # noqa: F401  (registers MiniGrid-*)
import numpy as np
from minigrid.wrappers import ImgObsWrapper, RGBImgPartialObsWrapper

import ltlx.envs.registry  # noqa: F401  (registers ltlx/*)
from ltlx.envs.minigrid.labels import label
from ltlx.envs.minigrid.solver import solve
from ltlx.envs.minigrid.two_keys import DEFAULT_MAX_STEPS

TWO_KEYS = "ltlx/MiniGrid-TwoKeysTwoDoors-v0"
DOOR_KEY = "MiniGrid-DoorKey-8x8-v0"


def steps_per_second(make: Callable[[], gym.Env], steps: int, seed: int) -> tuple[float, tuple[int, ...]]:
    """Random-action throughput, resets included; also returns the observation shape."""
    env = make()
    rng = np.random.default_rng(seed)
    actions = rng.integers(env.action_space.n, size=steps)
    obs, _ = env.reset(seed=seed)
    episode = 0
    start = time.perf_counter()
    for a in actions:
        obs, _, terminated, truncated, _ = env.step(int(a))
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed, tuple(np.asarray(obs).shape)


def label_cost_us(calls: int, seed: int) -> float:
    """Microseconds per `label()` call, on states visited by a random walk."""
    env = gym.make(TWO_KEYS, observation="symbolic")
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    base = env.unwrapped
    total = 0.0
    for _ in range(calls // 100):
        env.step(int(rng.integers(7)))
        start = time.perf_counter()
        for _ in range(100):
            label(base)
        total += time.perf_counter() - start
    return 1e6 * total / (calls // 100 * 100)


def solver_lengths(seeds: int) -> tuple[list[int], float]:
    env = gym.make(TWO_KEYS, observation="symbolic")
    lengths = []
    start = time.perf_counter()
    for seed in range(seeds):
        env.reset(seed=seed)
        lengths.append(len(solve(env)))
    return lengths, (time.perf_counter() - start) / seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps-symbolic", type=int, default=20_000)
    parser.add_argument("--steps-rgb", type=int, default=5_000)
    parser.add_argument("--solver-seeds", type=int, default=1000, help="layouts (reset seeds 0..N-1) to solve")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    rows = [
        ("symbolic", args.steps_symbolic,
         lambda: gym.make(TWO_KEYS, observation="symbolic"),
         lambda: ImgObsWrapper(gym.make(DOOR_KEY))),
        ("rgb", args.steps_rgb,
         lambda: gym.make(TWO_KEYS, observation="rgb"),
         lambda: ImgObsWrapper(RGBImgPartialObsWrapper(gym.make(DOOR_KEY), tile_size=8))),
    ]
    print("| observation | steps | TwoKeysTwoDoors steps/s (obs) | DoorKey-8x8 steps/s (obs) | ratio |")
    print("|---|---:|---:|---:|---:|")
    for name, steps, make_ours, make_ref in rows:
        ours, ours_shape = steps_per_second(make_ours, steps, args.seed)
        ref, ref_shape = steps_per_second(make_ref, steps, args.seed)
        print(f"| {name} | {steps} | {ours:,.0f} {ours_shape} | {ref:,.0f} {ref_shape} | {ours / ref:.2f} |")
    print(f"\nlabel() alone: {label_cost_us(20_000, args.seed):.2f} µs per call")

    if args.solver_seeds > 0:
        lengths, per_solve = solver_lengths(args.solver_seeds)
        q = statistics.quantiles(lengths, n=100, method="inclusive")
        print(
            f"\noptimal solution length over seeds 0..{args.solver_seeds - 1}: "
            f"min {min(lengths)}, p5 {q[4]:.0f}, median {statistics.median(lengths):.0f}, "
            f"mean {statistics.mean(lengths):.1f}, p95 {q[94]:.0f}, max {max(lengths)} "
            f"(max_steps {DEFAULT_MAX_STEPS}: max is {max(lengths) / DEFAULT_MAX_STEPS:.0%} of it); "
            f"{1000 * per_solve:.0f} ms per solve"
        )


if __name__ == "__main__":
    main()
