"""A trained explorer as a task policy for `ltlx eval`: plan on the formula's task graph, pursue edge goals.

`LtlxTaskPolicy` follows the eval engine's TaskPolicy protocol (structurally; explorer may not
import eval): `reset(i, compiled, obs_i, label_i)` at the start of sub-env i's episode, then
`act(obs, labels)` every step with the labels of the states the sub-envs are in now. Per sub-env
it keeps a `Pursuit` whose edges are weighed, pruned and valued with the explorer's learned edge
values (the same `EdgeEvaluator` as in training), and acts greedily with the low-level policy for
the current edge goal. After the task ends (accepted, violated, or no plan) it keeps acting with
the last goal; the evaluator decides when the episode stops.

`save_policy` / `load_task_policy` write and read `policy.pt` in a run folder: what the policy
needs and nothing else (agent build spec and weights, the goal layout, the explorer's statistics,
GVFs and stored states, and the explorer settings), loadable with `torch.load(weights_only=True)`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlx.agents.build import build_learner
from ltlx.agents.spec import plain_fields
from ltlx.explorer.config import ExplorerConfig, LspiConfig, RecombinationConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.explorer.pursuit import Pursuit, PursuitStep
from ltlx.files import atomic_path
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

POLICY_NAME = "policy.pt"
POLICY_FORMAT = "ltlx.policy/1"


class LtlxTaskPolicy:
    """Plan-and-pursue over any formula's task graph with a trained explorer's values."""

    method = "ltlx"

    def __init__(
        self, explorer: Explorer, *, edge_step_budget: int | None = None, env_step: int = 0, seed: int = 0, run: str = ""
    ) -> None:
        self.env_step, self.seed, self.run = env_step, seed, run
        """Metadata of the eval protocol: env steps behind the weights, training seed, run folder name."""
        self.explorer = explorer
        self.agent = explorer.agent
        self.layout = explorer.layout
        self.edge_step_budget = edge_step_budget or explorer.config.edge_step_budget
        self.pursuits: dict[int, Pursuit] = {}
        self.last: dict[int, PursuitStep] = {}
        self.goal_vec: dict[int, np.ndarray] = {}
        self.fresh: dict[int, bool] = {}
        self._obs: dict[int, np.ndarray] = {}
        self._tick: dict[int, int] = {}
        self._weigh: dict[int, Any] = {}
        self._label: dict[int, frozenset[str]] = {}

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: Any) -> None:
        pursuit = Pursuit(compiled, edge_step_budget=self.edge_step_budget)
        self.pursuits[i] = pursuit
        self._obs[i], self._tick[i] = np.asarray(obs_i), 0
        self._label[i] = self.explorer.labels.read(label_i)
        weigh = self.explorer.evaluator.weigher(compiled, lambda: (pursuit.node, self._obs[i], self._label[i], self._tick[i]))
        self._weigh[i] = weigh
        self.last[i] = pursuit.reset(self._label[i], weigh)
        self.fresh[i] = True
        self._set_goal(i)

    def _set_goal(self, i: int) -> None:
        goal = self.explorer.policy_goal(self.last[i].goal, self._label[i])
        if goal is not None:
            self.goal_vec[i] = self.layout.encode(goal)
        elif i not in self.goal_vec:
            self.goal_vec[i] = np.zeros(self.layout.dim, dtype=np.float32)

    def current_goal(self, i: int) -> Goal | None:
        return self.last[i].goal if i in self.last else None

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Greedy low-level actions for every sub-env's current edge goal."""
        n = len(obs)
        for i in range(n):
            if i not in self.pursuits:
                continue
            if self.fresh[i]:  # the reset state was already read in reset()
                self.fresh[i] = False
            elif not self.last[i].done:
                self._obs[i], self._tick[i] = np.asarray(obs[i]), self._tick[i] + 1
                self._label[i] = self.explorer.labels.read(labels[i])
                previous = self.last[i]
                self.last[i] = self.pursuits[i].step(self._label[i], self._weigh[i])
                if self.last[i].goal != previous.goal or self.last[i].edge != previous.edge:
                    self._set_goal(i)
        goals = np.stack([self.goal_vec.get(i, np.zeros(self.layout.dim, dtype=np.float32)) for i in range(n)])
        return self.agent.act(obs, goals, explore=False, step=0)


# ---- the policy file ------------------------------------------------------------------------------


def explorer_config_from_plain(data: dict[str, Any]) -> ExplorerConfig:
    d = dict(data)
    d["lspi"] = LspiConfig(**d["lspi"])
    d["recombination"] = RecombinationConfig(**d["recombination"])
    return ExplorerConfig(**d)


def save_policy(
    path: str | os.PathLike[str], explorer: Explorer, *, spec: dict[str, Any], templates: tuple[str, ...], step: int, seed: int = 0
) -> None:
    """Write what `load_task_policy` needs, atomically."""
    payload = {
        "format": POLICY_FORMAT,
        "step": step,
        "seed": seed,
        "spec": spec,
        "agent": explorer.agent.state_dict(),
        "layout": {"propositions": list(explorer.layout.propositions), "space": explorer.layout.space.value},
        "templates": list(templates),
        "explorer_config": plain_fields(explorer.config),
        "explorer": explorer.state_dict(with_queue=False),
        "actions": {"num_actions": explorer.actions.num_actions, "box_dim": explorer.actions.box_dim},
    }
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load_explorer(path: str | os.PathLike[str], device: str | torch.device = "cpu") -> tuple[Explorer, dict[str, Any]]:
    """The explorer saved in a policy file (with its agent), and the raw payload."""
    payload = torch.load(Path(path), map_location=device, weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != POLICY_FORMAT:
        raise ValueError(f"{path} is not an {POLICY_FORMAT} file")
    agent = build_learner(payload["spec"], device)
    agent.load_state_dict(payload["agent"])
    layout = GoalLayout(tuple(payload["layout"]["propositions"]), GoalSpace(payload["layout"]["space"]))
    actions = ActionSpec(**payload["actions"])
    explorer = Explorer(
        config=explorer_config_from_plain(payload["explorer_config"]), layout=layout,
        templates=tuple(payload["templates"]), agent=agent, actions=actions,
    )  # fmt: skip
    explorer.load_state_dict(payload["explorer"])
    return explorer, payload


def load_task_policy(run_dir: str | os.PathLike[str], device: str | torch.device = "cpu") -> LtlxTaskPolicy:
    """The task policy of a trained run (its latest `policy.pt`)."""
    path = Path(run_dir) / POLICY_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} has no {POLICY_NAME}: is it an ltlx training run that reached a checkpoint?")
    explorer, payload = load_explorer(path, device)
    return LtlxTaskPolicy(explorer, env_step=int(payload["step"]), seed=int(payload.get("seed", 0)), run=Path(run_dir).name)

