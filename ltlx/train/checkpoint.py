"""Checkpoints that a killed process cannot corrupt, and that cannot execute code when loaded.

Format: one file written by `torch.save` holding a dict of tensors, numbers, strings, lists and
dicts only (networks' and optimisers' state_dicts, RNG states, counters, optionally the replay
buffer's arrays), with a `format` key. Saving writes a temporary file in the same directory,
fsyncs it and `os.replace`s it over the target, so the target is always either the old or the
new complete checkpoint. Loading uses `torch.load(weights_only=True)`, which refuses pickled code.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

FORMAT = "ltlx.lowlevel/1"


def save_checkpoint(path: str | Path, payload: Mapping[str, Any]) -> None:
    """Write `payload` (plus the format tag) to `path` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save({"format": FORMAT, **payload}, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        # Whatever went wrong (KeyboardInterrupt included), keep the old checkpoint and leave no debris.
        Path(tmp).unlink(missing_ok=True)
        raise


def load_checkpoint(path: str | Path, map_location: str | torch.device = "cpu") -> dict[str, Any]:
    """Load a checkpoint written by `save_checkpoint`; ValueError if it is not one."""
    payload = torch.load(Path(path), map_location=map_location, weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not an {FORMAT} checkpoint")
    return payload
