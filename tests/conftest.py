"""Shared fixtures. Markers: `slow` (own command: bash scripts/test.sh --slow), `spot` (calls Spot)."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
