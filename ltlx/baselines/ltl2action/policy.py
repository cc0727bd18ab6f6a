"""LTL2Action's evaluation policy (`TaskPolicy`) and the loader for trained runs (settings: `config.py`).

At test time the policy conditions on the progressed formula exactly as in training: `reset`
rewrites the compiled formula into LTL2Action's grammar and progresses it by the first state's
label (ltlx evaluates LTL on s0 s1 …, so the first label counts — also in training); every `act`
after the first progresses it by the label of the state just reached, then takes the mode of the
policy (deterministic, as LTL2Action's evaluator does).
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlx.baselines.ltl2action.config import PPOConfig
from ltlx.baselines.ltl2action.ppo import LTL2ActionAgent
from ltlx.run_files import RUN_CHECKPOINT_FORMAT as CHECKPOINT_FORMAT
from ltlx.run_files import read_run_file, rebuilding
from ltlx.ltl.formula import Formula
from ltlx.ltl.labels import LabelCodec
from ltlx.ltl.ltl2action_progression import progress, to_ltl2action
from ltlx.ltl.spot_backend import parse_tree
from ltlx.taskgraph.compile import CompiledFormula

CHECKPOINT_NAME = "checkpoint.pt"
# The run engine's checkpoint layout, ltlx.train.checkpoint.FORMAT (train is a layer above this one).


def formula_of(compiled: CompiledFormula) -> Formula:
    """The compiled task as a formula in LTL2Action's grammar."""
    return to_ltl2action(parse_tree(compiled.normalized))


class LTL2ActionTaskPolicy:
    """`TaskPolicy` of the evaluation protocol (structural): reset(i, compiled, obs_i, label_i), act(obs, labels)."""

    method = "ltl2action"

    def __init__(self, agent: LTL2ActionAgent, propositions: Sequence[str], *, env_step: int, seed: int, run: str) -> None:
        self.agent = agent
        self.propositions = tuple(propositions)
        self.labels = LabelCodec(self.propositions)
        self.env_step, self.seed, self.run = env_step, seed, run
        self.formulas: dict[int, Formula] = {}
        self._fresh: set[int] = set()
        self.deterministic = True
        """Take the mode of the policy (True, as in evaluation) or sample from it."""

    def reset(self, i: int, compiled: CompiledFormula, obs_i: Any, label_i: Any) -> None:
        self.formulas[i] = progress(formula_of(compiled), self.labels.read(label_i))
        self._fresh.add(i)

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Labels are those of `obs` (the states just reached); the first call after reset(i) skips env i's,
        which reset already read."""
        for i in range(len(obs)):
            if i in self._fresh:
                self._fresh.discard(i)
            elif i in self.formulas:
                self.formulas[i] = progress(self.formulas[i], self.labels.read(labels[i]))
        missing = [i for i in range(len(obs)) if i not in self.formulas]
        if missing:
            raise RuntimeError(f"act() before reset() for sub-envs {missing}")
        actions, _, _ = self.agent.act(obs, [self.formulas[i] for i in range(len(obs))], deterministic=self.deterministic)
        return actions


def agent_metadata(agent: LTL2ActionAgent, obs_dim: int, action_dim: int, discrete: bool) -> dict[str, Any]:
    """What `load_task_policy` needs to rebuild the agent; stored in every checkpoint."""
    return {
        "obs_dim": obs_dim,
        "propositions": list(agent.vocab.propositions),
        "action_dim": action_dim,
        "discrete": discrete,
    }


def load_task_policy(run_dir: str | Path, device: str | torch.device = "cpu") -> LTL2ActionTaskPolicy:
    """The policy of a trained `ltl2action` run (its latest checkpoint); RunFileError if the
    checkpoint is damaged or not an ltl2action run's."""
    run_dir = Path(run_dir)
    path = run_dir / CHECKPOINT_NAME
    ckpt = read_run_file(path, device, expected=CHECKPOINT_FORMAT)
    with rebuilding(path, f"an {CHECKPOINT_FORMAT} checkpoint of an ltl2action run"):
        meta = ckpt["meta"]
        agent = LTL2ActionAgent(
            meta["obs_dim"], meta["propositions"], action_dim=meta["action_dim"], discrete=meta["discrete"],
            config=PPOConfig(**ckpt["ppo_config"]), device=device,
        )  # fmt: skip
        agent.load_state_dict(ckpt["agent"])
        env_step, seed = operator.index(ckpt["loop"]["step"]), operator.index(ckpt["seed"])
    agent.model.eval()
    return LTL2ActionTaskPolicy(agent, meta["propositions"], env_step=env_step, seed=seed, run=run_dir.name)
