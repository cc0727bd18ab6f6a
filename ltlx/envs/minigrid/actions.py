"""The seven actions of the paper's MiniGrid task (§4.2), in the order the paper lists them.

MiniGrid's own `Actions` enum has no Backward and has a `done` no-op; the paper's action set is
Forward, Backward, TurnLeft, TurnRight, Pickup, Dropoff, Toggle. The env and the solver share this
enum so that a plan from the solver is a valid action list for the env without any mapping.
"""

from __future__ import annotations

import enum


class Action(enum.IntEnum):
    """Discrete action ids of `ltlx/MiniGrid-TwoKeysTwoDoors-v0` (`Discrete(7)`)."""

    FORWARD = 0
    """Move one cell in the facing direction if that cell is empty or an open door."""
    BACKWARD = 1
    """Move one cell against the facing direction (keeping the direction) if that cell is free."""
    TURN_LEFT = 2
    """Turn 90° counter-clockwise."""
    TURN_RIGHT = 3
    """Turn 90° clockwise."""
    PICKUP = 4
    """Pick up the key in front, only when the hands are empty (the inventory holds one item)."""
    DROP = 5
    """Drop the carried key onto the cell in front, only when that cell is empty."""
    TOGGLE = 6
    """Toggle the door in front: a locked door opens (and unlocks) only with the key of its colour."""
