"""Plain types shared by every layer (no imports from ltlx)."""

from __future__ import annotations

Literal = tuple[str, bool]
"""A proposition and its required truth value: ("y", False) stands for !y."""

Cube = tuple[Literal, ...]
"""A conjunction of literals, sorted by proposition; () is `true`."""

Label = frozenset[str]
"""The set of propositions that hold in one state."""
