"""Restoring an optimizer from a checkpoint under the run's own settings."""

from __future__ import annotations

from typing import Any

import torch


def restore_optimizer(optimizer: torch.optim.Optimizer, state: dict[str, Any]) -> None:
    """Load the optimizer's moments and step counts from `state`, keeping the settings it was built
    with (learning rate, betas, eps, ...). torch's `load_state_dict` also brings back the saved
    settings, so a run forked with another `lr` would train at the source's rate; the config is
    what says what this run uses."""
    settings = [{key: value for key, value in group.items() if key != "params"} for group in optimizer.param_groups]
    optimizer.load_state_dict(state)
    for group, own in zip(optimizer.param_groups, settings, strict=True):
        group.update(own)
