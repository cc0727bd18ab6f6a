"""A toy ltlx run of a few seconds, trained in-process, for the CLI tests that read a trained run
(`ltlx inspect`, `ltlx eval --set`)."""

from __future__ import annotations

from pathlib import Path

import yaml

from ltlx.config.registry import load_registry
from ltlx.config.run_dir import CONFIG_NAME
from ltlx.config.strict import to_plain
from ltlx.train.explore import train_explorer

TINY_TOY = ["total_steps=800", "env.num_envs=2", "explorer.log_every=400", "explorer.refresh_every=200",
            "explorer.lspi.warmup=200", "agent.learning_starts=100"]  # fmt: skip


def train_tiny_toy(path: Path, *overrides: str) -> Path:
    """Train the `toy` experiment for 800 steps into run folder `path` (with its resolved config);
    `overrides`: further config keys, e.g. env.name=toy-continuous."""
    cfg = load_registry().experiment("toy", [*TINY_TOY, *overrides])
    path.mkdir(parents=True)
    (path / CONFIG_NAME).write_text(yaml.safe_dump(to_plain(cfg), sort_keys=False))
    train_explorer(cfg, run_dir=path)
    return path
