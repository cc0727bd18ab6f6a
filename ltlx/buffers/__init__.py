"""Replay storage for the goal-conditioned learner: goal segments with labels, hindsight relabelling."""

from ltlx.buffers.relabel import RelabelStrategy, achieved_mask, hindsight_goals
from ltlx.buffers.replay import Batch, ReplayConfig, RewardFn, SegmentReplayBuffer

__all__ = [
    "Batch",
    "RelabelStrategy",
    "ReplayConfig",
    "RewardFn",
    "SegmentReplayBuffer",
    "achieved_mask",
    "hindsight_goals",
]
