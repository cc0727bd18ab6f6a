"""What a run's minibatches teach its critic: how the sampled n-step returns end.

    python3 benchmarks/minibatch_returns.py --run RUN [--set FIELD=VALUE ...] [--batches 40] [--out returns.csv]

Loads the replay buffer from the run's `checkpoint.pt` into the buffer the run trains with
(`build_components`, the resolved config; `--set` changes fields of `agent.replay` for the draw,
e.g. `--set violation_share=0.5`) and samples minibatches as the learner does (relabelling
included). Each sampled row's return ends in R = +1 (its goal reached within the n steps), in
R = −1 (a maintain literal broken) or in neither (it bootstraps). The table gives the three
shares and, for the −1 rows, how many had a hindsight goal (relabelled, or a violation goal): where almost no row ends in −1 the
critic has next to nothing to learn constraints from.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ltlx.buffers.config import ReplayConfig
from ltlx.config.registry import apply_overrides
from ltlx.config.run_dir import load_run_config
from ltlx.config.strict import ConfigError, from_mapping, to_plain
from ltlx.files import write_csv_atomic

COLUMNS = ("run", "env_step", "setting", "rows", "reached", "violated", "neither", "violated_relabelled")


def sample_shares(run: Path, sets: list[str], batches: int, seed: int = 0) -> dict[str, Any]:
    """One CSV row: the shares of `batches` minibatches of the run's batch size drawn from its replay."""
    import torch

    from ltlx.train.checkpoint import CHECKPOINT_NAME
    from ltlx.train.explore import build_components

    config = load_run_config(run)
    replay = from_mapping(ReplayConfig, apply_overrides(to_plain(config.agent.replay), sets), "--set")
    config = dataclasses.replace(config, agent=dataclasses.replace(config.agent, replay=replay))
    if not (run / CHECKPOINT_NAME).is_file():
        raise ValueError(f"{run} has no {CHECKPOINT_NAME}")
    parts = build_components(config)
    parts.env.close()
    state = torch.load(run / CHECKPOINT_NAME, map_location="cpu", weights_only=True)
    parts.buffer.load_state_dict(state["buffer"])
    rng = np.random.default_rng(seed)
    rewards, relabelled = [], []
    for _ in range(batches):
        batch = parts.buffer.sample(config.agent.batch_size, rng)
        rewards.append(batch.reward)
        relabelled.append(batch.relabelled)
    r, h = np.concatenate(rewards), np.concatenate(relabelled)
    return {
        "run": run.name, "env_step": int(parts.buffer.total), "setting": " ".join(sets) or "as trained", "rows": len(r),
        "reached": round(float((r > 0).mean()), 4), "violated": round(float((r < 0).mean()), 4),
        "neither": round(float((r == 0).mean()), 4), "violated_relabelled": int(((r < 0) & h).sum()),
    }  # fmt: skip


def table(rows: list[dict[str, Any]]) -> str:
    lines = ["| run | replay steps | setting | rows | ends in R = +1 | R = −1 (of them relabelled) | neither |", "|---|---:|---|---:|---:|---:|---:|"]
    lines += [
        f"| {r['run']} | {r['env_step']} | {r['setting']} | {r['rows']} | {r['reached']:.3f} | {r['violated']:.4f} ({r['violated_relabelled']}) | {r['neither']:.3f} |"
        for r in rows
    ]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, nargs="+", required=True, help="trained run folders with a checkpoint.pt")
    parser.add_argument("--set", dest="sets", action="append", default=[], metavar="FIELD=VALUE",
                        help="a field of agent.replay for the draw (repeatable), e.g. violation_share=0.5")  # fmt: skip
    parser.add_argument("--batches", type=int, default=40, help="minibatches drawn per run")
    parser.add_argument("--out", type=Path, default=None, help="the CSV (none: print only)")
    args = parser.parse_args(argv)
    try:
        rows = [sample_shares(run, args.sets, args.batches) for run in args.run]
    except (ConfigError, ValueError, KeyError) as err:
        print(f"error: {str(err).splitlines()[0]}", file=sys.stderr)
        return 2
    print(table(rows))
    if args.out is not None:
        write_csv_atomic(args.out, COLUMNS, rows)
        print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
