"""Environments: ZoneEnv (MuJoCo), MiniGrid two-keys/two-doors, and a toy grid for tests.

Importing `ltlx.envs.registry` registers the gymnasium ids (lazily: no simulator is imported);
this package itself imports nothing, so the plain-data catalog (`ltlx.envs.catalog`) loads
without gymnasium. Every ltlx env shares one label interface: `env.unwrapped.propositions` is
the sorted tuple of proposition names, and `info["label"]` (on reset and every step) is the
sorted tuple of those that hold.
"""
