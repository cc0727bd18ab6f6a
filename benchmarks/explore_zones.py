"""Benchmark: the explorer's training throughput on ZoneEnv and its hypothesis sampling rate.

1. Throughput: `ltlx train zones --preset quick` (or `--run RUN_DIR` of one already trained): env
   steps per second and the share of training time spent in the env, the learner (acting and
   gradient updates), LSPI, hypotheses (sampling, compiling, pick-best-of-5) and the rest (pursuit
   bookkeeping, goal statistics), read from the run's last metrics.csv row.
2. Hypotheses per second: the trained explorer (policy.pt) samples `--hypotheses` hypotheses
   (Algorithm 3 with pruning, weighting and the path check), with the compile cache on (warmed
   by one pass) and off.

    python3 benchmarks/explore_zones.py                       # trains the quick preset first
    python3 benchmarks/explore_zones.py --run results/runs/zones/<run>
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from ltlx.explorer.policy import POLICY_NAME, load_explorer
from ltlx.taskgraph.compile import clear_cache


def throughput(run: Path) -> dict[str, float]:
    row = pd.read_csv(run / "metrics.csv").iloc[-1]
    parts = {k: float(row[f"time/{k}_s"]) for k in ("env", "learner", "lspi", "hypotheses", "other")}
    # other_s (the per-step bookkeeping) contains the task starts, whose sampling and picking are
    # also in hypotheses_s: subtract them so the shares are disjoint.
    parts["other"] = max(parts["other"] - parts["hypotheses"], 0.0)
    total = float(row["time/elapsed_s"])
    out = {"steps": float(row["step"]), "elapsed_s": total, "sps": float(row["step"]) / total}
    out |= {f"share_{k}": v / total for k, v in parts.items()}
    return out


def sampling_rate(run: Path, n: int, use_cache: bool, seed: int = 0) -> tuple[float, int]:
    explorer, _ = load_explorer(run / POLICY_NAME)
    explorer.sampler.use_cache = use_cache
    rng = np.random.default_rng(seed)
    clear_cache()
    if use_cache:  # warm the cache with one pass, as a long run would have
        for k in range(n):
            explorer.sampler.sample(explorer.tracker, explorer.verdicts, explorer.evaluator, rng, step=0, hyp_id=k)
        rng = np.random.default_rng(seed)
    found = 0
    tick = time.perf_counter()
    for k in range(n):
        h, _ = explorer.sampler.sample(explorer.tracker, explorer.verdicts, explorer.evaluator, rng, step=0, hyp_id=k)
        found += h is not None
    return n / (time.perf_counter() - tick), found


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", type=Path, default=None, help="a trained zones run (default: train the quick preset)")
    p.add_argument("--results", type=Path, default=Path("results"))
    p.add_argument("--hypotheses", type=int, default=300)
    args = p.parse_args()
    torch.set_num_threads(1)
    run = args.run
    if run is None:
        cmd = ["ltlx", "train", "zones", "--preset", "quick", "-q", "--results", str(args.results)]
        run = Path(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])
    t = throughput(run)
    print(f"run {run}")
    print(f"throughput: {t['steps']:.0f} env steps in {t['elapsed_s']:.0f} s = {t['sps']:.0f} steps/s")
    print("  share of time: " + ", ".join(f"{k[6:]} {v:.1%}" for k, v in t.items() if k.startswith("share_")))
    for cache in (True, False):
        rate, found = sampling_rate(run, args.hypotheses, cache)
        print(f"hypotheses/s with the compile cache {'on ' if cache else 'off'}: {rate:.0f} ({found}/{args.hypotheses} found a path)")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
