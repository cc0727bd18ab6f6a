"""MiniGrid two keys / two locked doors (paper §4.2): the env, its labeller, layouts and a solver.

Importing this package imports minigrid; `ltlx.envs` itself only registers the id by string.
"""

from ltlx.envs.minigrid.actions import Action
from ltlx.envs.minigrid.labels import PROPOSITIONS, label
from ltlx.envs.minigrid.layout import REFERENCE_LAYOUT, TwoKeysLayout, sample_layout
from ltlx.envs.minigrid.solver import solve
from ltlx.envs.minigrid.two_keys import TASK_FORMULA, Observation, TwoKeysTwoDoorsEnv

__all__ = [
    "PROPOSITIONS",
    "REFERENCE_LAYOUT",
    "TASK_FORMULA",
    "Action",
    "Observation",
    "TwoKeysLayout",
    "TwoKeysTwoDoorsEnv",
    "label",
    "sample_layout",
    "solve",
]
