"""ZoneEnv speed: env steps per second on one core, next to the bare-physics bound.

    python3 benchmarks/zones_speed.py                  # table
    python3 benchmarks/zones_speed.py --json out.json  # also write the figures as JSON

For each configuration the bound is measured in the same run on the same model: a bare loop that
writes the action into `ctrl` and calls `mj_step` 10 times (one `mj_step(..., nstep=10)` call)
per env step, over as many `MjData` as the configuration has robots, starting from the same
layouts and driven by the same actions, with no observation, label, clipping or gymnasium work.
The ratio env / bound is what the observation, label and API overhead leaves of the physics
speed. The vector env's target is a ratio >= 0.6.

The process is pinned to one CPU and numpy's thread pools are limited to one thread, so the
figures are single-core numbers. Time is the process's CPU time (`time.process_time`), so other
jobs sharing the machine slow neither side of the ratio; wall-clock rates are printed alongside.
Bound and env runs alternate, and each figure is the median of --repeats runs.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import ltlx.envs.registry  # noqa: E402, F401  (registers the ids)
from ltlx.envs.zones.layout import sample_layout  # noqa: E402
from ltlx.envs.zones.model import build_model  # noqa: E402
from ltlx.envs.zones.params import variant_params  # noqa: E402

GYM_IDS = {"ltl2action": "ltlx/Zones-v0", "deepltl": "ltlx/ZonesDeepLTL-v0"}


def _actions(steps: int, n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (steps, n, 2)).astype(np.float32)


Timer = Callable[[], tuple[float, float]]
"""One timed run: returns (CPU seconds, wall seconds)."""


def _clock() -> tuple[float, float]:
    return time.process_time(), time.perf_counter()


def _since(start: tuple[float, float]) -> tuple[float, float]:
    cpu, wall = _clock()
    return cpu - start[0], wall - start[1]


def _interleaved(runs: dict[str, Timer], env_steps: int, repeats: int) -> dict[str, tuple[float, float]]:
    """Median (CPU, wall) env steps per second of each run, the runs alternating repeat by repeat."""
    rates: dict[str, list[tuple[float, float]]] = {k: [] for k in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            cpu, wall = run()
            rates[name].append((env_steps / cpu, env_steps / wall))
    return {k: (statistics.median(r[0] for r in v), statistics.median(r[1] for r in v)) for k, v in rates.items()}


def bound(variant: str, n: int, steps: int, seed: int) -> Timer:
    """Bare `mj_step` x 10 per env step over n MjData sharing one model (the physical bound)."""
    params = variant_params(variant)
    model, nstep = build_model(params), params.frame_skip  # the model every ZoneEnv of this variant uses
    acts = _actions(steps, n, seed).astype(np.float64)

    def run() -> tuple[float, float]:
        datas = [mujoco.MjData(model) for _ in range(n)]
        for i, data in enumerate(datas):
            layout = sample_layout(np.random.default_rng(seed + i), params)
            data.qpos[:] = (*layout.robot_pos, layout.robot_yaw)
        ctrls = [d.ctrl for d in datas]
        step = mujoco.mj_step
        start = _clock()
        for act in acts:
            for i in range(n):
                ctrls[i][:] = act[i]
                step(model, datas[i], nstep)
        return _since(start)

    return run


def single_env(variant: str, steps: int, seed: int) -> Timer:
    """`gymnasium.make` env (with its TimeLimit/OrderEnforcing wrappers), reset when an episode ends."""
    acts = _actions(steps, 1, seed)[:, 0]

    def run() -> tuple[float, float]:
        env = gym.make(GYM_IDS[variant])
        env.reset(seed=seed)
        start = _clock()
        for act in acts:
            _, _, terminated, truncated, _ = env.step(act)
            if terminated or truncated:
                env.reset()
        return _since(start)

    return run


def vector_env(variant: str, n: int, steps: int, seed: int) -> Timer:
    """`gymnasium.make_vec` (the ZoneVectorEnv entry point), NEXT_STEP autoreset."""
    acts = _actions(steps, n, seed)

    def run() -> tuple[float, float]:
        venv = gym.make_vec(GYM_IDS[variant], num_envs=n)
        venv.reset(seed=seed)
        start = _clock()
        for act in acts:
            venv.step(act)
        return _since(start)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description="ZoneEnv env steps per second vs the bare mj_step bound")
    parser.add_argument("--variant", choices=sorted(GYM_IDS), default="ltl2action")
    parser.add_argument("--env-steps", type=int, default=20_000, help="env steps per timed run and configuration")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[16, 64], help="vector env sizes N")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per figure (median reported)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cpu", type=int, default=0, help="CPU to pin the process to (-1: no pinning)")
    parser.add_argument("--json", type=str, default=None, help="also write the figures to this JSON file")
    args = parser.parse_args()
    if args.cpu >= 0 and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu})

    configs = [("single env (gym.make)", 1, args.env_steps, single_env(args.variant, args.env_steps, args.seed))]
    for n in args.num_envs:
        steps = max(1, args.env_steps // n)
        configs.append((f"vector env N={n}", n, steps, vector_env(args.variant, n, steps, args.seed)))
    rows = []
    for name, n, steps, env_run in configs:
        rates = _interleaved({"env": env_run, "bound": bound(args.variant, n, steps, args.seed)}, steps * n, args.repeats)
        (env_cpu, env_wall), (bound_cpu, bound_wall) = rates["env"], rates["bound"]
        rows.append(
            {"config": name, "n": n, "env": env_cpu, "bound": bound_cpu, "ratio": env_cpu / bound_cpu,
             "env_wall": env_wall, "bound_wall": bound_wall, "ratio_wall": env_wall / bound_wall}
        )

    print(f"ZoneEnv speed, variant {args.variant}, {args.env_steps} env steps per run, median of {args.repeats}, one core")
    print("env steps per CPU-second (wall-clock rates in brackets)")
    print(f"{'configuration':<24}{'env':>10}{'bound':>10}{'ratio':>7}   {'[env':>8}{'bound':>8}{'ratio]':>8}")
    for r in rows:
        print(
            f"{r['config']:<24}{r['env']:>10,.0f}{r['bound']:>10,.0f}{r['ratio']:>7.2f}   "
            f"{r['env_wall']:>8,.0f}{r['bound_wall']:>8,.0f}{r['ratio_wall']:>7.2f}]"
        )
    if args.json:
        meta = {
            "variant": args.variant,
            "env_steps": args.env_steps,
            "repeats": args.repeats,
            "mujoco": mujoco.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        }
        with open(args.json, "w") as f:
            json.dump({"meta": meta, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
