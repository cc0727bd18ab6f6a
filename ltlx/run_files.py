"""Reading the torch files of a run folder (checkpoints, policies) without trusting them.

Every such file is a dict with a `format` tag. `read_run_file` loads it with
`torch.load(weights_only=True)` (pickled code is refused, and torch's advice to retry without
`weights_only` is never passed on), puts tensors saved on another device where they are asked for,
and checks the tag; `rebuilding` turns a missing entry or a value of the wrong shape into a
one-line error naming the file.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import torch

RUN_CHECKPOINT_FORMAT = "ltlx.run/2"
"""The layout of the run engine's checkpoint.pt: the method's entries, `rng` and `loop`."""


class RunFileError(ValueError):
    """A policy or checkpoint file of a run folder is damaged, foreign or of another format; the
    message is one line naming the file."""


def read_run_file(path: str | os.PathLike[str], map_location: str | torch.device, *, expected: str) -> dict[str, Any]:
    """The payload of a run folder's torch file whose format tag is `expected`.

    `weights_only=True` refuses pickled code, so torch's advice on a refused file (retry with
    `weights_only=False`) is never passed on; `map_location` puts tensors saved on another device
    (a GPU) onto the one asked for.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} {'is not a file' if path.exists() else 'does not exist'}")
    try:
        payload = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as err:  # torch raises many types for damaged files; the file is what is wrong
        if isinstance(err, OSError) and err.filename is not None:  # unreadable path: the error names it
            raise
        raise RunFileError(f"{path} is damaged or not an ltlx file (torch cannot read it as one)") from None
    found = payload.get("format") if isinstance(payload, dict) else None
    if found != expected:
        what = f"format {found!r}" if isinstance(found, str) else "no ltlx format tag"
        raise RunFileError(f"{path} is not an {expected} file ({what})")
    return payload


@contextmanager
def rebuilding(path: str | os.PathLike[str], what: str) -> Iterator[None]:
    """Around code that rebuilds objects from a file's payload: a missing entry, or a value of the
    wrong type or shape, means the file is not `what` (damaged inside, or written by other code)."""
    try:
        yield
    except KeyError as err:
        raise RunFileError(f"{path} is not {what} (it has no {err.args[0]!r} entry)") from None
    except (TypeError, ValueError, IndexError, AttributeError, RuntimeError) as err:
        detail = (str(err).splitlines() or [""])[0][:200]
        raise RunFileError(f"{path} is not {what} ({type(err).__name__}: {detail})") from None
