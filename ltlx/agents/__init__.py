"""The edge-conditioned low-level learner: goal-conditioned SAC and Double DQN, networks, goal samplers."""

from ltlx.agents.dqn import DQNAgent, DQNConfig, make_dqn
from ltlx.agents.goal_samplers import GoalSampler, SingleEdgeGoalSampler
from ltlx.agents.sac import SACAgent, SACConfig, make_sac

__all__ = [
    "DQNAgent",
    "DQNConfig",
    "GoalSampler",
    "SACAgent",
    "SACConfig",
    "SingleEdgeGoalSampler",
    "make_dqn",
    "make_sac",
]
