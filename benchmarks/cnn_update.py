"""Benchmark: what one Double DQN update costs on MiniGrid's RGB observations, and where it goes.

    python3 benchmarks/cnn_update.py                       # CPU, the `minigrid` experiment's learner
    python3 benchmarks/cnn_update.py --device cuda         # on a GPU
    python3 benchmarks/cnn_update.py --set agent.dqn.cnn_stem=patch --threads 2

For the `minigrid` experiment's learner (RGB 56×56×3 observations, its CNN and Q head, batch
`agent.batch_size`), in one process and on one batch kept on the device:

* `update_ms`: `DQNAgent.update` — the Double DQN target (online and target nets on s'), Q(s, a),
  the TD loss, backward, gradient clipping and the Adam step: what the run engine pays per update;
* `sample_ms`: drawing and relabelling that batch from a filled `SegmentReplayBuffer` and moving
  it to the device (the engine's other per-update cost);
* `bare_ms`: one forward and backward of the same network on the same batch (no target, no
  optimiser), the floor a training step cannot go under;
* `ratio`: update_ms / bare_ms;
* `load1`: the machine's one-minute load average when the row was written (on a shared machine
  the absolute figures scale with it; the ratios and the variants' relative cost much less).

Each figure is the median of `--repeats` timings after `--warmup` untimed ones. Writes one CSV row
per call to `--out` (appending) and prints it.
"""

from __future__ import annotations

import argparse
import csv
import functools
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

from ltlx.agents.build import make_learner
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.registry import load_registry
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.taskgraph.goals import GoalLayout, GoalSpace, goal_reward

COLUMNS = ("device", "threads", "variant", "batch", "update_ms", "sample_ms", "bare_ms", "ratio", "load1", "torch", "machine")


def _median_ms(fn: object, repeats: int, warmup: int, sync: object) -> float:
    for _ in range(warmup):
        fn()  # type: ignore[operator]
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()  # type: ignore[operator]
        sync()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return 1000.0 * statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (the run engine's agent.num_threads)")
    parser.add_argument("--set", action="append", default=[], help="override of the `minigrid` experiment, e.g. agent.batch_size=64")
    parser.add_argument("--variant", default="", help="a name for this row (default: the --set overrides)")
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None, help="CSV to append the row to")
    args = parser.parse_args(argv)

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    config = load_registry().experiment("minigrid", overrides=args.set)
    device = torch.device(args.device)
    env = make_vector_env("minigrid", 4, dict(config.env.kwargs))
    layout = GoalLayout(ENVS["minigrid"].propositions, GoalSpace(config.task_graph.goal_space))
    agent = make_learner("dqn", env.single_observation_space, env.single_action_space, layout.dim,
                         sac=config.agent.sac, dqn=config.agent.dqn, device=device)  # fmt: skip

    # A buffer filled with real observations from random play, so sampling pays the real copies.
    buffer = SegmentReplayBuffer(
        obs_shape=env.single_observation_space.shape, obs_dtype=env.single_observation_space.dtype,
        action_shape=(), action_dtype=np.int64, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout), config=config.agent.replay, gamma=config.agent.dqn.gamma,
    )
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    goal = np.zeros(layout.dim, dtype=np.float32)
    for _ in range(max(10, 4 * config.agent.batch_size // 100)):
        steps_obs, steps_next, steps_act, steps_lab = [], [], [], []
        for _ in range(100):
            action = rng.integers(env.single_action_space.n, size=4)
            next_obs, _, _, _, info = env.step(action)
            steps_obs.append(obs[0]), steps_next.append(next_obs[0]), steps_act.append(action[0])
            steps_lab.append([p in info["label"][0] for p in layout.propositions])
            obs = next_obs
        buffer.add_segment(
            obs=np.stack(steps_obs), actions=np.asarray(steps_act), next_obs=np.stack(steps_next),
            labels=np.asarray(steps_lab), start_label=np.asarray(steps_lab[0]), goal=goal, env_terminated=False,
        )
    env.close()

    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)
    batch = buffer.sample(config.agent.batch_size, rng).to_torch(device)
    update_ms = _median_ms(lambda: agent.update(batch), args.repeats, args.warmup, sync)
    sample_ms = _median_ms(lambda: buffer.sample(config.agent.batch_size, rng).to_torch(device), args.repeats, args.warmup, sync)

    q_net = agent.q_net  # type: ignore[attr-defined]

    def bare() -> None:
        q_net.zero_grad(set_to_none=True)
        q_net(batch.obs, batch.goal).sum().backward()

    bare_ms = _median_ms(bare, args.repeats, args.warmup, sync)
    row = {
        "device": device.type if device.type != "cuda" else torch.cuda.get_device_name(device),
        "threads": args.threads,
        "variant": args.variant or (" ".join(args.set) or "default"),
        "batch": config.agent.batch_size,
        "update_ms": round(update_ms, 2),
        "sample_ms": round(sample_ms, 2),
        "bare_ms": round(bare_ms, 2),
        "ratio": round(update_ms / bare_ms, 2),
        "load1": round(os.getloadavg()[0], 1),  # other processes on the cores inflate every figure
        "torch": torch.__version__,
        "machine": platform.processor() or platform.machine(),
    }
    print(", ".join(f"{k} {v}" for k, v in row.items()))
    if args.out is not None:
        new = not args.out.exists()
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with args.out.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            if new:
                writer.writeheader()
            writer.writerow(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
