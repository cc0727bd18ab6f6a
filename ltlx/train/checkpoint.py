"""Checkpoints that a killed process cannot corrupt, and that cannot execute code when loaded.

Format: one file written by `torch.save` holding a dict of tensors, numbers, strings, lists and
dicts only (networks' and optimisers' state_dicts, RNG states, counters, optionally the replay
buffer's arrays), with a `format` key naming the layout. Saving writes a temporary file in the same
directory, fsyncs it and `os.replace`s it over the target, so the target is always either the old
or the new complete checkpoint; temporary files a killed save left behind are removed by the next
save. Loading uses `torch.load(weights_only=True)`, which refuses pickled code; a file that is not
such a checkpoint (damaged, truncated, foreign, or of another layout) is reported as such.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from ltlx.run_files import RUN_CHECKPOINT_FORMAT, RunFileError, read_run_file

FORMAT = RUN_CHECKPOINT_FORMAT
CHECKPOINT_NAME = "checkpoint.pt"


class CheckpointError(RunFileError):
    """A file is not a loadable ltlx checkpoint."""


def save_checkpoint(path: str | Path, payload: Mapping[str, Any]) -> None:
    """Write `payload` (plus the format tag) to `path` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(path.name + ".*.tmp"):
        stale.unlink(missing_ok=True)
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


def load_checkpoint(path: str | Path, map_location: str | torch.device = "cpu", *, expected: str = FORMAT) -> dict[str, Any]:
    """Load a checkpoint written by `save_checkpoint`; CheckpointError if it is not one."""
    try:
        return read_run_file(path, map_location, expected=expected)
    except FileNotFoundError as err:
        raise CheckpointError(str(err)) from None
    except RunFileError as err:
        raise CheckpointError(str(err)) from None
