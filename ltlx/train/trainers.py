"""Which training method each registry `method:` runs: the one table that names methods for training.

Every trainer builds its env with `ltlx.envs.vector.make_vector_env`, its learner from the
experiment's sections, and runs its method on the engine (`ltlx.train.engine.run`), so resume,
checkpoints, CSV logs, cadence and progress are the same for all. `ltlx.eval.loaders` is the
matching table for loading trained runs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gymnasium.vector import AutoresetMode

from ltlx.config.schema import ExperimentConfig
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.train.engine import ProgressFn

Evaluator = Callable[[int, Any], None]
"""evaluator(env_step, task_policy): the learning-curve hook (appends to RUN/eval/<suite>.csv)."""
Trainer = Callable[[ExperimentConfig, Path, bool, Evaluator | None, ProgressFn | None], None]


def _explorer(config: ExperimentConfig, run_dir: Path, resume: bool, evaluator: Evaluator | None, progress: ProgressFn | None) -> None:
    from ltlx.train.explore import train_explorer

    train_explorer(config, run_dir=run_dir, resume=resume, progress=progress, evaluator=evaluator)


def _gcrl(config: ExperimentConfig, run_dir: Path, resume: bool, evaluator: Evaluator | None, progress: ProgressFn | None) -> None:
    from ltlx.baselines.gcrl.config import GCRLConfig
    from ltlx.train.gcrl import train_gcrl

    info = ENVS[config.env.name]
    # GCRL-LTL trains reach(p) primitives without LTL; its metrics log their reach success, and its
    # learning curve on the LTL suite (plan + avoid with the live critic) goes to RUN/eval/.
    train_gcrl(
        make_vector_env(config.env.name, config.env.num_envs, config.env.kwargs), config.gcrl or GCRLConfig(), config.agent,
        propositions=info.propositions, total_steps=config.total_steps, seed=config.seed, run_dir=run_dir,
        checkpoint_every=config.checkpoint_every, eval_env=make_vector_env(config.env.name, config.env.num_envs, config.env.kwargs),
        eval_every=config.eval_every, resume=resume, progress=progress, device=config.device,
        input_scale=info.observation_scale, distance_spans=info.distance_spans, task_hook=evaluator,
    )  # fmt: skip


def _ltl2action(config: ExperimentConfig, run_dir: Path, resume: bool, evaluator: Evaluator | None, progress: ProgressFn | None) -> None:
    from ltlx.baselines.ltl2action.config import LTL2ActionConfig
    from ltlx.train.ltl2action import train_ltl2action

    cfg = config.ltl2action or LTL2ActionConfig()
    # PPO's parallel envs are the experiment's sub-envs.
    cfg = dataclasses.replace(cfg, ppo=dataclasses.replace(cfg.ppo, num_envs=config.env.num_envs))
    env = make_vector_env(config.env.name, config.env.num_envs, config.env.kwargs, autoreset_mode=AutoresetMode.DISABLED)
    train_ltl2action(
        env, cfg, propositions=ENVS[config.env.name].propositions, total_steps=config.total_steps, seed=config.seed,
        run_dir=run_dir, checkpoint_every=config.checkpoint_every, eval_every=config.eval_every, evaluator=evaluator,
        resume=resume, progress=progress, device=config.device,
    )  # fmt: skip


TRAINERS: dict[str, Trainer] = {"ltlx": _explorer, "protogoal": _explorer, "gcrl-ltl": _gcrl, "ltl2action": _ltl2action}
"""Keyed by the registry's `METHODS` (tests/train/test_trainers.py checks they match)."""


def train(config: ExperimentConfig, run_dir: Path, *, resume: bool, evaluator: Evaluator | None, progress: ProgressFn | None) -> None:
    """Train `config` into `run_dir` (a fresh run folder, or one to resume)."""
    TRAINERS[config.method](config, run_dir, resume, evaluator, progress)
