"""LTL2Action's settings and its PPO hyperparameters, importable without torch (the registry schema embeds them)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, kw_only=True, slots=True)
class PPOConfig:
    """Defaults: LTL2Action's ZoneEnv command (`--frames-per-proc 4096 --batch-size 2048 --lr 0.0003
    --discount 0.998 --entropy-coef 0.003 --epochs 10`) and torch-ac's defaults for the rest."""

    num_envs: int = 16
    """Parallel environments (`--procs`)."""
    frames_per_proc: int = 4096
    """Steps per environment per rollout: a rollout holds num_envs × frames_per_proc transitions."""
    epochs: int = 10
    batch_size: int = 2048
    """Minibatch size (transitions)."""
    gamma: float = 0.998
    lr: float = 3e-4
    gae_lambda: float = 0.95
    entropy_coef: float = 0.003
    value_loss_coef: float = 0.5
    max_grad_norm: float = 0.5
    clip_eps: float = 0.2
    adam_eps: float = 1e-8

    def __post_init__(self) -> None:
        for name in ("num_envs", "frames_per_proc", "epochs", "batch_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 < self.gamma <= 1.0 or not 0.0 <= self.gae_lambda <= 1.0:
            raise ValueError(f"need 0 < gamma <= 1 and 0 <= gae_lambda <= 1, got {self.gamma}, {self.gae_lambda}")
        if self.clip_eps <= 0 or self.lr <= 0:
            raise ValueError("clip_eps and lr must be positive")

    @property
    def rollout_size(self) -> int:
        return self.num_envs * self.frames_per_proc


@dataclass(frozen=True, kw_only=True, slots=True)
class LTL2ActionConfig:
    sampler: str = "Until_1_2_1_1"
    """Training task distribution, LTL2Action's sampler id (`Until_a_b_c_d`; spec zoneenv.md §6.1)."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO hyperparameters; defaults are LTL2Action's ZoneEnv run."""
    max_task_resamples: int = 100
    """Formulas decided by the first state's label (e.g. starting in an avoided zone) are redrawn up to this often."""
    num_threads: int = 2
    """torch.set_num_threads (the dev machines have 2 shared cores)."""

    def __post_init__(self) -> None:
        if self.num_threads < 1 or self.max_task_resamples < 0:
            raise ValueError("num_threads must be >= 1 and max_task_resamples >= 0")
        if not self.sampler.startswith("Until_"):
            raise ValueError(f"sampler: only LTL2Action's Until_a_b_c_d samplers are implemented, got {self.sampler!r}")
