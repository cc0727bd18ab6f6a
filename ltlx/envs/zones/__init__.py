"""ZoneEnv (Vaezipoor et al. 2021) on the official `mujoco` bindings.

Modules, in dependency order: `params` (one frozen dataclass per variant), `model` (MJCF),
`layout` (placement sampling), `sensors` (vectorised lidar, labels, wall sensor), `sim` (N robots
sharing one MjModel), then `env` (`ZoneEnv`, the gymnasium env), `vector` (`ZoneVectorEnv`),
`rendering` (MuJoCo rgb_array) and `drawing` (matplotlib top-down pictures).

Nothing is imported here, so importing `env` or `vector` does not load matplotlib, and `drawing`
needs no OpenGL context.
"""
