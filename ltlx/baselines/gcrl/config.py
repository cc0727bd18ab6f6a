"""GCRL-LTL's settings, importable without torch, numpy or Spot (the registry schema embeds them)."""

from __future__ import annotations

from dataclasses import dataclass

VALUE_THRESHOLD = 0.85
"""GCRL-LTL's `value_threshold`."""
OMEGA = 5.0
"""GCRL-LTL's OMEGA: a Büchi loop's cost counts this many times beside its prefix's."""


@dataclass(frozen=True, kw_only=True, slots=True)
class GCRLConfig:
    """What GCRL-LTL adds to the shared learner (the experiment's `agent:` section: SAC, replay,
    update budget): its run-time avoidance, planning costs and training goals."""

    value_threshold: float = VALUE_THRESHOLD
    """Avoidance: steer away when V(s, z) exceeds this and V(s, g)."""
    blend_weights: tuple[float, float] = (1.0, 1.0)
    """Weights of the safe and the masked goal action under danger (GCRL-LTL: [1, 1])."""
    min_value: float = 1e-3
    """V is clamped to [min_value, 1] before the edge cost −log V."""
    edge_step_budget: int = 1000
    """Steps on one plan edge before the pursuit gives it up and replans (GCRL-LTL never does: one episode)."""
    omega: float = OMEGA
    """Infinite-horizon tasks: a lasso costs prefix + omega × loop (GCRL-LTL's Büchi-loop planning)."""
    goal_timeout: int | None = None
    """Training goals end after this many steps (None: only on success or the env's end)."""
    eval_episodes: int = 100
    """Fixed (layout, reach goal) pairs of the low-level evaluation during training."""

    def __post_init__(self) -> None:
        if not 0.0 < self.min_value < 1.0:
            raise ValueError(f"min_value must be in (0, 1), got {self.min_value}")
        if not self.omega >= 0.0:
            raise ValueError(f"omega must be >= 0, got {self.omega}")
        if self.edge_step_budget < 1 or self.eval_episodes < 1:
            raise ValueError("edge_step_budget and eval_episodes must be >= 1")
        if self.goal_timeout is not None and self.goal_timeout < 1:
            raise ValueError(f"goal_timeout must be >= 1 or null, got {self.goal_timeout}")
