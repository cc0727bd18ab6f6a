"""Environments: ZoneEnv (MuJoCo), MiniGrid two-keys/two-doors, and a toy grid for tests.

Importing this package registers the gymnasium ids (lazily: no simulator is imported).
Every ltlx env shares one label interface: `env.unwrapped.propositions` is the sorted tuple of
proposition names, and `info["label"]` (on reset and every step) is the sorted tuple of those
that hold.
"""

from ltlx.envs.registry import register_envs

register_envs()
