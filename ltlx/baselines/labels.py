"""Reading labels as the evaluation protocol hands them over (shared by both baselines)."""

from __future__ import annotations

from typing import Any

import numpy as np


def label_set(label: Any, propositions: tuple[str, ...]) -> frozenset[str]:
    """A label as the set of true propositions: from a bool vector in proposition order, or from names."""
    arr = np.asarray(label if label is not None else (), dtype=object if not isinstance(label, np.ndarray) else None)
    if arr.dtype == np.bool_ or (arr.shape == (len(propositions),) and all(isinstance(v, bool | np.bool_) for v in arr)):
        return frozenset(p for p, v in zip(propositions, arr, strict=True) if v)
    return frozenset(str(p) for p in arr)
