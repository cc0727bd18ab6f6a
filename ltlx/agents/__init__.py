"""The edge-conditioned low-level learner: goal-conditioned SAC and Double DQN, networks, goal samplers.

Import the modules themselves (`ltlx.agents.sac`, ...): this package stays empty so that its
torch-free settings (`ltlx.agents.config`) load without torch.
"""
