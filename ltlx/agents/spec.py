"""Learners as plain data: the spec format, and config dataclasses to plain dicts and back.

A spec (`Learner.spec()`) is {"algo": "sac" | "dqn", "obs_shape": [...], "goal_dim": int,
"action_dim": int (SAC) | "num_actions": int (DQN), "config": {...}}; policy files store it as is,
so it holds lists, numbers and strings only (readable by `torch.load(weights_only=True)`).
`ltlx.agents.build.build_learner` turns it back into a learner.
"""

from __future__ import annotations

import dataclasses
from typing import Any


def plain_fields(config: Any) -> dict[str, Any]:
    """A (nested) config dataclass as a dict of plain values, tuples as lists."""
    out = {}
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        out[f.name] = plain_fields(v) if dataclasses.is_dataclass(v) else (list(v) if isinstance(v, tuple) else v)
    return out


def fields_with_tuples(fields: dict[str, Any]) -> dict[str, Any]:
    """`plain_fields`' output of a flat config, lists back to tuples: the config's keyword arguments."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
