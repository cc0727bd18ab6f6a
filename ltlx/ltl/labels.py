"""Labels — the sets of atomic propositions true in a state — in the forms ltlx meets them.

`LabelCodec(propositions)` converts between
- names: a frozenset of the true propositions (what automata and goals read);
- a row: a bool vector (P,) in proposition order (what goal vectors and buffers store);
- a code: an int whose bit k is proposition k (what label-pattern tables are keyed by);
- a matrix: bool (N, P), one row per sub-env, read from a vector env's `info["label"]`, which is
  either that array already (batched envs such as ZoneEnv) or an object array with one tuple of
  true propositions per sub-env (gymnasium's `SyncVectorEnv`; None for sub-envs it did not reset).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np


class LabelCodec:
    def __init__(self, propositions: Sequence[str]) -> None:
        self.propositions = tuple(propositions)
        self._index = {p: k for k, p in enumerate(self.propositions)}

    def row(self, names: Iterable[str]) -> np.ndarray:
        """The bool row (P,) of a label given by its true propositions; KeyError for unknown ones."""
        out = np.zeros(len(self.propositions), dtype=bool)
        for p in names:
            if p not in self._index:
                raise KeyError(f"unknown proposition {p!r}; expected one of {self.propositions}")
            out[self._index[p]] = True
        return out

    def names(self, row: Any) -> frozenset[str]:
        """The true propositions of a bool row (P,)."""
        flags = np.asarray(row, dtype=bool)
        if flags.shape != (len(self.propositions),):
            raise ValueError(f"a label row has {len(self.propositions)} entries, got shape {flags.shape}")
        return frozenset(p for p, on in zip(self.propositions, flags.tolist(), strict=True) if on)

    def decode(self, code: int) -> frozenset[str]:
        """The true propositions of a label's bit code (bit k: proposition k)."""
        return frozenset(p for k, p in enumerate(self.propositions) if code >> k & 1)

    def read(self, label: Any) -> frozenset[str]:
        """One label in any form: a bool row, an iterable of names, one name, or None (nothing true)."""
        if label is None:
            return frozenset()
        if isinstance(label, str):
            return frozenset([label])
        if isinstance(label, np.ndarray):
            return self.names(label) if label.dtype == np.bool_ else frozenset(str(p) for p in label.reshape(-1))
        items = list(label)
        if items and all(isinstance(v, bool | np.bool_) for v in items):
            return self.names(items)
        return frozenset(str(p) for p in items)

    def matrix(self, label_info: Any, num_envs: int, present: Any = None) -> np.ndarray:
        """A vector env's `info["label"]` as bool (num_envs, P); `present` (`info["_label"]`), when
        given, marks the sub-envs whose entry is set (the others come back all False)."""
        shape = (num_envs, len(self.propositions))
        if isinstance(label_info, np.ndarray) and label_info.dtype == np.bool_:
            if label_info.shape != shape:
                raise ValueError(f"label array of shape {label_info.shape}, expected {shape}")
            return label_info.copy()
        out = np.zeros(shape, dtype=bool)
        rows = range(num_envs) if present is None else np.flatnonzero(present)
        for i in rows:
            if label_info[i] is not None:
                out[i] = self.row(label_info[i])
        return out
