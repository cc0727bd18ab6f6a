"""A trained explorer as a task policy for `ltlx eval`: plan on the formula's task graph, pursue edge goals.

`PursuitTaskPolicy` follows the eval engine's TaskPolicy protocol (structurally; explorer may not
import eval): `reset(i, compiled, obs_i, label_i)` at the start of sub-env i's episode, then
`act(obs, labels)` every step with the labels of the states the sub-envs are in now. Per sub-env
it keeps a `SubEnvPursuit` around a `Pursuit`, and acts greedily with the low-level policy for the
current edge goal. After the task ends (accepted, violated, or no plan) it keeps acting with the
last goal; the evaluator decides when the episode stops.

How a method plans and when it picks a new goal vector is a `PursuitStyle`, composed in:
`PlannedPursuit` (method ltlx, `LtlxTaskPolicy`) plans with Dijkstra over edges weighed, pruned and
valued with the explorer's learned edge values (the same `EdgeEvaluator` as in training);
Proto-goal RL's greedy edge-by-edge style lives in `ltlx.baselines.protogoal.policy`.

`save_policy` / `load_task_policy` write and read `policy.pt` in a run folder: what the policy
needs and nothing else (agent build spec and weights, the goal layout, the explorer's statistics,
GVFs and stored states, and the explorer settings), loadable with `torch.load(weights_only=True)`.
"""

from __future__ import annotations

import operator
import os
import zlib
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np
import torch

from ltlx.agents.build import build_learner
from ltlx.agents.spec import plain_fields
from ltlx.explorer.config import ExplorerConfig, LspiConfig, RecombinationConfig
from ltlx.explorer.explorer import ActionSpec, Explorer
from ltlx.explorer.pursuit import Pursuit, PursuitStep, stay_as_reach
from ltlx.files import atomic_path
from ltlx.run_files import RunFileError, read_run_file, rebuilding
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.forced import ForcedEdges, with_forced_edges
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace
from ltlx.taskgraph.plan import EdgeWeight

POLICY_NAME = "policy.pt"
POLICY_FORMAT = "ltlx.policy/1"


@dataclass
class SubEnvPursuit:
    """One sub-env's episode: its pursuit, the state it is in, and the goal vector the policy acts on."""

    obs: np.ndarray
    label: frozenset[str]
    goal_vec: np.ndarray
    """Kept across episodes: a task that ends at once keeps acting with the previous goal."""
    next_vec: np.ndarray | None = None
    """The goal vector of what follows `goal_vec` (`Explorer.next_policy_goal`), kept with it;
    None: no next goal (a learner that reads one then gets all zeros)."""
    tick: int = 0
    """act() advances this episode: tells a caching edge weigher that the state has changed."""
    fresh: bool = True
    """reset() has read the current state already; the next act() must not advance on it."""
    pursuit: Pursuit = field(init=False)
    weigh: EdgeWeight = field(init=False)
    """The edge weight the pursuit (re)plans with."""
    last: PursuitStep = field(init=False)
    rng: np.random.Generator | None = None
    """This episode's own draws of evaluation ε (seeded from the episode's first state, so the
    result does not depend on which other episodes share the vector env)."""


class PursuitStyle(Protocol):
    """How one method pursues a sub-env's task graph."""

    method: str

    def start(self, compiled: CompiledFormula, env: SubEnvPursuit, edge_step_budget: int) -> tuple[Pursuit, EdgeWeight]:
        """The sub-env's pursuit and the edge weight it plans with; both may read `env`'s state
        whenever they plan, so they see the state the sub-env is in then."""
        ...

    def refresh(self, previous: PursuitStep | None, step: PursuitStep) -> bool:
        """Whether `step` (after `previous`; None at reset) sets the goal vector anew."""
        ...


def planning_weight(explorer: Explorer, compiled: CompiledFormula, learned: EdgeWeight, where: Callable[[], tuple[int, frozenset[str]]]) -> EdgeWeight:
    """The edge weight ltlx plans `compiled` with: the `learned` one, and on infinite tasks (with
    the explorer's `forced_edges`) 0 first for the edges the automaton takes by itself on the labels
    seen in training (`where()`: the pursuit's node and current label; a node that is no node of
    the graph, e.g. -1, judges every edge by its source's entry labels)."""
    forced = None
    labels = explorer.tracker.observed_labels()
    if compiled.task_graph.infinite and explorer.config.forced_edges and labels:  # no label seen: nothing to judge by
        forced = ForcedEdges(compiled, labels)
    return with_forced_edges(forced, learned, where)


class PlannedPursuit:
    """Method ltlx: Dijkstra over the explorer's learned edge weights; the goal vector follows the
    pursued (edge, goal)."""

    method = "ltlx"

    def __init__(self, explorer: Explorer) -> None:
        self.explorer = explorer

    def start(self, compiled: CompiledFormula, env: SubEnvPursuit, edge_step_budget: int) -> tuple[Pursuit, EdgeWeight]:
        pursuit = Pursuit(
            compiled, edge_step_budget=edge_step_budget, max_retries=self.explorer.config.eval_retries,
            exclude_deviations=self.explorer.config.exclude_deviations,
        )  # fmt: skip
        learned = self.explorer.planning_evaluator().weigher(compiled, lambda: (pursuit.node, env.obs, env.label, env.tick))
        return pursuit, planning_weight(self.explorer, compiled, learned, lambda: (pursuit.node, env.label))

    def refresh(self, previous: PursuitStep | None, step: PursuitStep) -> bool:
        return previous is None or step.goal != previous.goal or step.edge != previous.edge


class PursuitTaskPolicy:
    """Pursue any formula's task graph per sub-env in a `style`, acting with the explorer's agent."""

    def __init__(
        self, explorer: Explorer, style: PursuitStyle, *, edge_step_budget: int | None = None, env_step: int = 0,
        seed: int = 0, run: str = "",
    ) -> None:  # fmt: skip
        self.env_step, self.seed, self.run = env_step, seed, run
        """Metadata of the eval protocol: env steps behind the weights, training seed, run folder name."""
        self.explorer = explorer
        self.style = style
        self.method = style.method
        self.agent = explorer.agent
        self.layout = explorer.layout
        self.edge_step_budget = edge_step_budget or explorer.config.edge_step_budget
        self.envs: dict[int, SubEnvPursuit] = {}
        self.eval_seed = seed

    def seed_eval(self, seed: int) -> None:
        """The seed of evaluation ε's draws (eval calls it once per evaluation)."""
        self.eval_seed = seed

    @property
    def last(self) -> Mapping[int, PursuitStep]:
        """Each started sub-env's latest pursuit step."""
        return {i: env.last for i, env in self.envs.items()}

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: Any) -> None:
        self.agent.forget(np.array([i]))
        previous = self.envs.get(i)
        goal_vec = previous.goal_vec if previous is not None else np.zeros(self.layout.dim, dtype=np.float32)
        next_vec = previous.next_vec if previous is not None else None
        env = SubEnvPursuit(obs=np.asarray(obs_i), label=self.explorer.labels.read(label_i), goal_vec=goal_vec, next_vec=next_vec)
        if self.explorer.config.eval_epsilon > 0 and self.explorer.actions.num_actions is not None:
            first = zlib.crc32(np.ascontiguousarray(obs_i).tobytes()) ^ zlib.crc32(compiled.formula.encode())
            env.rng = np.random.default_rng([self.eval_seed, first])
        env.pursuit, env.weigh = self.style.start(compiled, env, self.edge_step_budget)
        self.envs[i] = env
        self._record(env, None, env.pursuit.reset(env.label, env.weigh))

    def _record(self, env: SubEnvPursuit, previous: PursuitStep | None, step: PursuitStep) -> None:
        """Keep `step`; where the style says so, set the goal vector, strengthened at the state
        the goal was picked in (no goal: keep acting with the one before)."""
        env.last = step
        if self.style.refresh(previous, step):
            if step.stay and step.goal is not None and self.explorer.config.stay_goal == "reach":
                # Handed over as it is: the reach form holds already where a stay is pursued.
                goal: Goal | None = stay_as_reach(step.goal)
            else:
                goal = self.explorer.policy_goal(step.goal, env.label)
            if goal is not None:
                env.goal_vec = self.layout.encode(goal)
                upcoming = self.explorer.next_policy_goal(env.pursuit, step, goal, env.label, env.weigh)
                env.next_vec = None if upcoming is None else self.layout.encode(upcoming)

    def current_goal(self, i: int) -> Goal | None:
        return self.envs[i].last.goal if i in self.envs else None

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Greedy low-level actions for every sub-env's current edge goal (with `eval_epsilon`, a
        uniformly random discrete action instead, as often)."""
        n = len(obs)
        for i in range(n):
            env = self.envs.get(i)
            if env is None:
                continue
            if env.fresh:
                env.fresh = False
            elif not env.last.done:
                env.obs, env.tick, env.label = np.asarray(obs[i]), env.tick + 1, self.explorer.labels.read(labels[i])
                self._record(env, env.last, env.pursuit.step(env.label, env.weigh))
        zeros = np.zeros(self.layout.dim, dtype=np.float32)
        goals = np.stack([self.envs[i].goal_vec if i in self.envs else zeros for i in range(n)])
        if self.agent.reads_next_goal:
            upcoming = [self.envs[i].next_vec if i in self.envs else None for i in range(n)]
            next_goals = np.stack([zeros if v is None else v for v in upcoming])
            actions = self.agent.act(obs, goals, explore=False, step=0, next_goal=next_goals)
        else:
            actions = self.agent.act(obs, goals, explore=False, step=0)
        epsilon, num_actions = self.explorer.config.eval_epsilon, self.explorer.actions.num_actions
        for i, env in self.envs.items():
            if env.rng is not None and i < n and env.rng.random() < epsilon:
                actions[i] = env.rng.integers(num_actions)
        return actions


class LtlxTaskPolicy(PursuitTaskPolicy):
    """Plan-and-pursue over any formula's task graph with a trained explorer's values: a
    `PursuitTaskPolicy` in the `PlannedPursuit` style."""

    def __init__(self, explorer: Explorer, **metadata: Any) -> None:
        """`metadata`: `PursuitTaskPolicy`'s keywords (edge_step_budget, env_step, seed, run)."""
        super().__init__(explorer, PlannedPursuit(explorer), **metadata)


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
    """The explorer saved in a policy file (with its agent), and the raw payload; RunFileError
    if the file is not a complete policy file."""
    payload = read_run_file(path, device, expected=POLICY_FORMAT)
    with rebuilding(path, f"an {POLICY_FORMAT} file"):
        operator.index(payload["step"])  # the task policies take step and seed as integers
        operator.index(payload.get("seed", 0))
        agent = build_learner(payload["spec"], device)
        agent.load_state_dict(payload["agent"])
        layout = GoalLayout(tuple(payload["layout"]["propositions"]), GoalSpace(payload["layout"]["space"]))
        actions = ActionSpec.of_learner(payload["spec"], payload["actions"]["num_actions"])
        explorer = Explorer(
            config=explorer_config_from_plain(payload["explorer_config"]), layout=layout,
            templates=tuple(payload["templates"]), agent=agent, actions=actions,
        )  # fmt: skip
        explorer.load_state_dict(payload["explorer"])
    return explorer, payload


P = TypeVar("P", bound=PursuitTaskPolicy)


def load_run_task_policy(
    run_dir: str | os.PathLike[str], policy: Callable[..., P], device: str | torch.device, *, kind: str
) -> P:
    """`policy(explorer, **metadata)` on the explorer of a run's latest `policy.pt`; `kind` ("an ltlx")
    names the run in the error."""
    path = Path(run_dir) / POLICY_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} has no {POLICY_NAME}: is it {kind} training run that reached a checkpoint?")
    explorer, payload = load_explorer(path, device)
    return policy(explorer, env_step=int(payload["step"]), seed=int(payload.get("seed", 0)), run=Path(run_dir).name)


def load_task_policy(run_dir: str | os.PathLike[str], device: str | torch.device = "cpu") -> LtlxTaskPolicy:
    """The task policy of a trained run (its latest `policy.pt`)."""
    return load_run_task_policy(run_dir, LtlxTaskPolicy, device, kind="an ltlx")


EVALUATION_RULES: dict[str, tuple[type, ...]] = {
    "eval_retries": (int, type(None)),
    "eval_epsilon": (float, int),
    "forced_edges": (bool,),
    "stay_goal": (str,),
    "next_goal": (bool,),
    "mastered_controllable": (bool,),
    "tau_proven": (float, int, type(None)),
    "eval_last_resort": (bool,),
}
"""Explorer settings a trained run's weights can be evaluated under, with the YAML types each takes:
the task policy's own rules, and `mastered_controllable` and `tau_proven`, which re-judge the run's
goal statistics for its plans (`mastered_controllable` sets the planning rule,
`eval_mastered_controllable`: at evaluation the training rule has nothing left to judge)."""


def evaluation_rules(rules: Mapping[str, Any]) -> dict[str, Any]:
    """`rules` ({name: value}, names as in `EVALUATION_RULES`, optionally prefixed `explorer.`) as
    {name: value}; ValueError naming the rule for an unknown name or a value of the wrong type
    (the ranges are the config's own, checked when the rules are applied)."""
    plain: dict[str, Any] = {}
    for key, value in rules.items():
        name = key.removeprefix("explorer.")
        if name not in EVALUATION_RULES:
            raise ValueError(f"{key!r} is not an evaluation rule (known: {', '.join('explorer.' + n for n in EVALUATION_RULES)})")
        types = EVALUATION_RULES[name]
        if isinstance(value, bool) and bool not in types or not isinstance(value, types):
            wanted = " or ".join("null" if t is type(None) else t.__name__ for t in types)
            raise ValueError(f"explorer.{name}: expected {wanted}, got {value!r}")
        plain[name] = value
    return plain


def apply_evaluation_rules(explorer: Explorer, rules: Mapping[str, Any]) -> None:
    """Evaluate `explorer` under `rules` (see `evaluation_rules`); ValueError for a bad rule or value."""
    plain = evaluation_rules(rules)
    if not plain:
        return
    if "mastered_controllable" in plain:
        plain["eval_mastered_controllable"] = plain.pop("mastered_controllable")
    if "tau_proven" in plain and plain["tau_proven"] is not None:
        plain["tau_proven"] = float(plain["tau_proven"])
    explorer.reconfigure(replace(explorer.config, **plain))
