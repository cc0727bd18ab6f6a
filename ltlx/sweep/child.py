"""What a sweep's job process does before it runs `ltlx`: tie itself to the process that started it.

On Linux the child asks the kernel to send it SIGTERM when its parent dies (prctl
PR_SET_PDEATHSIG), so a sweep killed with SIGKILL, or a Ray worker that is cancelled, leaves no
training running on that it no longer watches: the run folder's lock is released, and the next
sweep resumes the trial from its last checkpoint. Elsewhere the child runs on and its rerun waits
for the run lock like any second writer.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys

PARENT_ENV = "LTLX_SWEEP_PARENT"
"""The pid of the process that started this one: if it died before the prctl call took effect,
the child exits at once instead of running orphaned."""

_PR_SET_PDEATHSIG = 1


def die_with_parent() -> None:
    """Ask for SIGTERM when the parent dies (Linux); exit now if it already has."""
    parent = os.environ.pop(PARENT_ENV, "")  # not passed on to what this process starts
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if parent.isdigit() and os.getppid() != int(parent):
        sys.exit(143)

