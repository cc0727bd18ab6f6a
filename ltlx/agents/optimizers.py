"""Restoring an optimizer from a checkpoint under the run's own settings."""

from __future__ import annotations

from typing import Any

import torch


def restore_optimizer(optimizer: torch.optim.Optimizer, state: dict[str, Any]) -> None:
    """Load the optimizer's moments and step counts from `state`, keeping the learning rate it was
    built with. torch's `load_state_dict` also brings back the saved rate, so a run forked with
    another `lr` would train at the source's rate; the config is what says what this run uses."""
    rates = [group["lr"] for group in optimizer.param_groups]
    optimizer.load_state_dict(state)
    for group, rate in zip(optimizer.param_groups, rates, strict=True):
        group["lr"] = rate
