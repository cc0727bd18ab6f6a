"""The Ray backend: each job is a Ray task that runs the same `ltlx` process a local job would,
on whichever node has `threads` CPUs free. `ray` is the optional extra `pip install 'ltlx[ray]'`.

Without an address it starts a local Ray instance (`ray.init()` with `jobs × threads` CPUs);
`--address HOST:PORT` (or `ray://HOST:PORT`, or `auto`) joins a running cluster. A job writes its
run folder and log at the paths the sweep gives it, so on a cluster the sweep folder must be on a
file system every node mounts at the same path, and ltlx must be installed on every node.
Retries are the sweep's (Ray's own task retries are off), so both backends resume and report
failed trials the same way.
"""

from __future__ import annotations

import os
import re
import socket
import time
from pathlib import Path
from typing import Any

from ltlx.sweep.backends import Exit, Launch, spawn

CONNECT_TIMEOUT_S = 5.0
"""How long the address check waits for a TCP connection: `ray.init` itself would retry for minutes."""

CLIENT_PORT = 10001
"""The Ray client server's default port (`ray://HOST` without a port)."""


class RayUnavailable(RuntimeError):
    """Ray is not installed, or the cluster cannot be reached; the message is one line."""


def check_address(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Fail fast, in one line, when HOST:PORT (or ray://HOST[:PORT]) accepts no connection."""
    if address in ("auto", "local"):
        return
    match = re.fullmatch(r"(ray://)?(\[[^\]]+\]|[^:/\s]+)(?::(\d+))?/?", address.strip())
    if match is None or (match.group(1) is None and match.group(3) is None):
        raise RayUnavailable(f"--address {address!r}: expected HOST:PORT, ray://HOST[:PORT] or auto")
    host = match.group(2).strip("[]")
    port = int(match.group(3) or CLIENT_PORT)
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as err:
        reason = err.strerror or type(err).__name__.replace("Error", "").lower() or str(err)
        raise RayUnavailable(
            f"cannot reach the Ray cluster at {address}: {reason} (start one with `ray start --head` there, or omit --address for a local Ray)"
        ) from None


def require_ray() -> Any:
    """The ray module, or a one-line RayUnavailable saying how to install it."""
    try:
        import ray
    except ImportError:
        raise RayUnavailable("--backend ray needs Ray: pip install 'ltlx[ray]' (or pip install ray)") from None
    return ray


def run_job(launch: Launch) -> tuple[int, float]:
    """The Ray task: the job's process on this node, waited for; (exit code, wall seconds)."""
    started = time.monotonic()
    process = spawn(launch)
    try:
        code = process.wait()
    finally:
        if process.poll() is None:  # the task was cancelled: take the job down with it
            process.terminate()
    return code, time.monotonic() - started


class RayBackend:
    def __init__(self, *, address: str | None, jobs: int | None, threads: int) -> None:
        if address is not None:
            check_address(address)
        ray = require_ray()
        self._ray = ray
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
        if address is None:
            options["num_cpus"] = (jobs or max(1, (os.cpu_count() or 1) // threads)) * threads
        try:
            ray.init(address=address, **options)
        except (ConnectionError, RuntimeError, ValueError) as err:
            raise RayUnavailable(f"cannot start or join Ray at {address or 'a local instance'}: {str(err).splitlines()[0] if str(err) else type(err).__name__}") from None
        cpus = int(ray.cluster_resources().get("CPU", threads))
        self.capacity = jobs or max(1, cpus // threads)
        self.threads = threads
        self._task = ray.remote(run_job).options(num_cpus=threads, max_retries=0)
        self._running: dict[Any, Launch] = {}

    def submit(self, launch: Launch) -> None:
        self._running[self._task.remote(launch)] = launch

    def wait(self, timeout: float) -> list[Exit]:
        if not self._running:
            return []
        ray = self._ray
        ready, rest = ray.wait(list(self._running), num_returns=1, timeout=timeout)
        if ready and rest:
            more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
            ready += more
        ended = []
        for ref in ready:
            launch = self._running.pop(ref)
            try:
                code, wall = ray.get(ref)
            except Exception as err:  # noqa: BLE001 - a lost worker or node: the job failed, the sweep goes on
                _append(launch.log, f"ray: the task failed: {type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}")
                code, wall = -1, 0.0
            ended.append(Exit(launch.job, int(code), float(wall)))
        return ended

    def stop(self) -> None:
        for ref in self._running:
            self._ray.cancel(ref, force=True)
        self._running.clear()

    def close(self) -> None:
        self.stop()
        self._ray.shutdown()


def _append(log: Path, line: str) -> None:
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a", encoding="utf-8") as fh:
        fh.write(line + "\n")
