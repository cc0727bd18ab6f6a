"""The one place that seeds random, numpy and torch, sets threads and determinism, and saves RNG states."""

from __future__ import annotations

import os
import random
from typing import Any

import numpy as np
import torch


def configure_torch(num_threads: int = 2, deterministic: bool = True) -> None:
    """Thread count (2 by default: the dev machines have 2 shared cores) and deterministic kernels."""
    torch.set_num_threads(num_threads)
    if deterministic:
        # CUDA matmuls are only deterministic with a fixed cuBLAS workspace; harmless on CPU.
        os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
        torch.use_deterministic_algorithms(True, warn_only=True)


def seed_everything(seed: int) -> np.random.Generator:
    """Seed Python, numpy's global RNG and torch (CPU and CUDA); return a fresh Generator for the caller."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)
    return np.random.default_rng(seed)


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """All RNG states as plain data and tensors (safe for torch.load(weights_only=True))."""
    state: dict[str, Any] = {
        "python": random.getstate(),
        "numpy_global": _legacy_numpy_state(),
        "numpy_generator": rng.bit_generator.state,
        "torch": torch.get_rng_state(),
    }
    if torch.cuda.is_available():
        state["torch_cuda"] = torch.cuda.get_rng_state_all()
    return state


def restore_rng_state(state: dict[str, Any], rng: np.random.Generator) -> None:
    """Restore what `rng_state` saved, including `rng`'s own bit-generator state (in place)."""
    random.setstate(_as_tuples(state["python"]))
    kind, keys, pos, has_gauss, cached = state["numpy_global"]
    np.random.set_state((kind, keys.numpy().astype(np.uint32), int(pos), int(has_gauss), float(cached)))
    rng.bit_generator.state = state["numpy_generator"]
    torch.set_rng_state(state["torch"])
    if "torch_cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["torch_cuda"])


def _legacy_numpy_state() -> tuple[str, torch.Tensor, int, int, float]:
    kind, keys, pos, has_gauss, cached = np.random.get_state()
    # uint32 keys as an int64 tensor: older torch releases have no uint32 tensors.
    return str(kind), torch.from_numpy(keys.astype(np.int64)), int(pos), int(has_gauss), float(cached)


def _as_tuples(x: Any) -> Any:
    """random.setstate wants nested tuples; a serialiser round trip may give lists."""
    return tuple(_as_tuples(v) for v in x) if isinstance(x, list | tuple) else x
