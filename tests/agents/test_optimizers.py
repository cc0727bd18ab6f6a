"""A learner restored from a checkpoint keeps the learning rate its own config gives it (a fork may change it)."""

from __future__ import annotations

import pytest
import torch

from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import make_dqn
from ltlx.agents.optimizers import restore_optimizer
from ltlx.agents.sac import make_sac


def test_restore_keeps_the_rate_and_loads_the_moments() -> None:
    weight = torch.nn.Parameter(torch.ones(3))
    saved = torch.optim.Adam([weight], lr=1e-3)
    weight.sum().backward()
    saved.step()
    fresh = torch.optim.Adam([weight], lr=5e-4, eps=1e-5, betas=(0.8, 0.9))
    restore_optimizer(fresh, saved.state_dict())
    group = fresh.param_groups[0]
    assert (group["lr"], group["eps"], group["betas"]) == (5e-4, 1e-5, (0.8, 0.9))
    assert torch.equal(fresh.state[weight]["exp_avg"], saved.state[weight]["exp_avg"])
    assert int(fresh.state[weight]["step"]) == 1


def test_dqn_and_sac_train_at_their_configs_rate_after_loading() -> None:
    source = make_dqn((4,), goal_dim=3, num_actions=2, config=DQNConfig(lr=1e-3, hidden=(8,)))
    forked = make_dqn((4,), goal_dim=3, num_actions=2, config=DQNConfig(lr=2e-4, hidden=(8,)))
    forked.load_state_dict(source.state_dict())
    assert [g["lr"] for g in forked.optimizer.param_groups] == [2e-4]
    sac_source = make_sac(4, 3, 2, SACConfig(hidden=(8,), actor_lr=1e-3, critic_lr=1e-3, alpha_lr=1e-3))
    sac_forked = make_sac(4, 3, 2, SACConfig(hidden=(8,), actor_lr=3e-4, critic_lr=2e-4, alpha_lr=1e-4))
    sac_forked.load_state_dict(sac_source.state_dict())
    rates = [opt.param_groups[0]["lr"] for opt in (sac_forked.actor_opt, sac_forked.critic_opt, sac_forked.alpha_opt)]
    assert rates == [3e-4, 2e-4, 1e-4]


def test_a_sac_checkpoint_without_a_tuned_alpha_does_not_fit_a_tuning_learner() -> None:
    fixed = make_sac(4, 3, 2, SACConfig(hidden=(8,), autotune_alpha=False))
    tuning = make_sac(4, 3, 2, SACConfig(hidden=(8,), autotune_alpha=True))
    with pytest.raises(KeyError, match="trained without autotune_alpha"):
        tuning.load_state_dict(fixed.state_dict())
