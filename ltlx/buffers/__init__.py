"""Replay storage for the goal-conditioned learner: goal segments with labels, hindsight relabelling.

Import the modules themselves (`ltlx.buffers.replay`, ...): this package stays empty so that its
torch-free settings (`ltlx.buffers.config`) load without torch.
"""
