"""The experiment registry's schema: frozen, keyword-only dataclasses with attribute docstrings.

Cross-field checks live in __post_init__ and only raise. Each layer's own section (learner, replay,
explorer, baselines) is a torch-free dataclass of that layer; an unknown key in YAML is always an error.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.baselines.gcrl.config import GCRLConfig
from ltlx.baselines.ltl2action.config import LTL2ActionConfig
from ltlx.buffers.config import ReplayConfig
from ltlx.config.strict import ConfigError
from ltlx.envs.catalog import ENVS
from ltlx.explorer.config import ExplorerConfig
from ltlx.ltl.templates import PAPER_TEMPLATES, TEMPLATES
from ltlx.taskgraph.goals import GoalSpace

METHODS = ("ltlx", "protogoal", "gcrl-ltl", "ltl2action")
"""The training methods, named here once; `ltlx.train.trainers` and `ltlx.eval.loaders` are keyed by them."""
METHOD_SECTIONS = {
    "ltlx": ("agent", "explorer"),
    "protogoal": ("agent", "explorer"),
    "gcrl-ltl": ("agent", "gcrl"),
    "ltl2action": ("ltl2action",),
}
"""The method-specific sections each method reads; setting another one is an error, not a no-op."""


DEVICE_PATTERN = re.compile(r"cpu|cuda(:[0-9]{1,3})?")
"""The torch devices a run may name; whether CUDA is present is checked when the run starts."""
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
"""Experiment and suite names: they become folder and file names under results/."""

SEED_LIMIT = 2**32
"""Seeds lie in [0, 2**32): NumPy's legacy seeding and gymnasium layouts take no other value."""


def check_seed(key: str, seed: int) -> None:
    if not 0 <= seed < SEED_LIMIT:
        raise ConfigError(f"{key}: must be in [0, 2**32), got {seed}")


def _check_env(key: str, name: str) -> None:
    if name not in ENVS:
        raise ConfigError(f"{key}: unknown environment {name!r} (known: {', '.join(sorted(ENVS))})")


@dataclass(frozen=True, kw_only=True, slots=True)
class EnvConfig:
    name: str
    """Environment short name from `ltlx/envs/catalog.py` (zones, zones-deepltl, minigrid, toy)."""
    num_envs: int = 1
    """Sub-environments stepped together during collection."""
    kwargs: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    """Keyword arguments for `gymnasium.make` (e.g. observation: symbolic), and ltlx's own
    `history: k`: the learner sees the last k distinct observations, newest first (`ltlx.envs.history`)."""

    def __post_init__(self) -> None:
        _check_env("name", self.name)
        if self.num_envs < 1:
            raise ConfigError(f"num_envs: must be >= 1, got {self.num_envs}")


@dataclass(frozen=True, kw_only=True, slots=True)
class TaskGraphConfig:
    goal_space: GoalSpace = GoalSpace.FULL
    """Which goal types the low-level policy can pursue (§3.1): reach, reach+reach_neg, reach+maintain_neg, full."""
    templates: tuple[str, ...] = PAPER_TEMPLATES
    """LTL templates the explorer fills with goals (names from `ltlx/ltl/templates.py`)."""
    exclusive: bool = False
    """Read task-graph goals knowing which propositions never hold together (the env's
    `EnvInfo.exclusive`: ZoneEnv's zones never overlap), in training and evaluation: a goal no
    label satisfies is dropped, and reach(!q) beside reach(p) of q's group is left out, p implying
    it (`ltlx.taskgraph.build.exclusive_goal`). False: Table 1's goals as they are, e.g.
    reach(W & !J & !R) ∧ maintain(!Y) for the avoidance tasks' first edge."""
    exclusive_in_training: bool = True
    """With `exclusive`: also compile the explorer's hypotheses so in training. False: training
    poses Table 1's goals, whose strengthened form keeps out of the other zones, and only the
    evaluations plan on graphs read one zone at a time (`zones-deepltl`: trained with it, two seeds
    patrolled less and solved fewer finite tasks than with Table 1's goals in training)."""

    def __post_init__(self) -> None:
        if not self.templates:
            raise ConfigError(f"templates: name at least one template (known: {', '.join(TEMPLATES)})")
        unknown = [t for t in self.templates if t not in TEMPLATES]
        if unknown:
            raise ConfigError(f"templates: unknown template {unknown[0]!r} (known: {', '.join(TEMPLATES)})")


AGENT_ALGOS = ("auto", "sac", "dqn")


@dataclass(frozen=True, kw_only=True, slots=True)
class AgentConfig:
    """The goal-conditioned low-level learner and its training budget: one section for every method
    that trains SAC or Double DQN (ltlx, protogoal, gcrl-ltl)."""

    algo: str = "auto"
    """sac, dqn, or auto: SAC for Box action spaces (ZoneEnv), Double DQN for Discrete ones (MiniGrid, toy)."""
    sac: SACConfig = field(default_factory=SACConfig)
    """SAC hyperparameters (`ltlx.agents.config.SACConfig`, field for field)."""
    dqn: DQNConfig = field(default_factory=DQNConfig)
    """Double DQN hyperparameters (`ltlx.agents.config.DQNConfig`, field for field); encoder: cnn for RGB."""
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    """Replay buffer and hindsight relabelling (`ltlx.buffers.config.ReplayConfig`)."""
    batch_size: int = 256
    learning_starts: int = 1_000
    """Env steps collected before the first gradient update."""
    updates_per_step: float = 0.25
    """Gradient updates per collected env transition (fractions accumulate: 0.25 = one per 4)."""
    action_noise_beta: float | None = None
    """SAC only: explore with colored noise of spectrum 1 / f^β (1 pink, 2 red; `ltlx.agents.exploration_noise`)
    instead of SAC's white noise. ZoneEnv needs it: white noise averages the saturated thrust to zero."""
    action_noise_length: int = 1_000
    """Steps per colored-noise sequence (its lowest frequency)."""
    num_threads: int = 1
    """torch.set_num_threads. 1 by default: on the shared 2-core dev machines a second thread made
    small-batch updates ~10x slower (contention), and LSPI's algebra runs in torch too."""

    def __post_init__(self) -> None:
        if self.algo not in AGENT_ALGOS:
            raise ConfigError(f"algo: unknown learner {self.algo!r} (known: {', '.join(AGENT_ALGOS)})")
        if self.batch_size < 1 or self.num_threads < 1:
            raise ConfigError("batch_size and num_threads must be >= 1")
        if self.learning_starts < 0 or self.updates_per_step < 0:
            raise ConfigError("learning_starts and updates_per_step must be >= 0")
        if self.action_noise_beta is not None and self.action_noise_beta < 0:
            raise ConfigError(f"action_noise_beta: must be >= 0 or null, got {self.action_noise_beta}")
        if self.action_noise_length < 2:
            raise ConfigError(f"action_noise_length: must be >= 2, got {self.action_noise_length}")
        if self.algo == "dqn" and self.action_noise_beta is not None:
            raise ConfigError("action_noise_beta: colored noise is for SAC's continuous actions, not dqn")


@dataclass(frozen=True, kw_only=True, slots=True)
class ExperimentConfig:
    name: str
    """Registry key (filled in from the YAML mapping key)."""
    description: str
    method: str = "ltlx"
    """ltlx, or a baseline run in the same engine: protogoal, gcrl-ltl, ltl2action."""
    env: EnvConfig
    task_graph: TaskGraphConfig = field(default_factory=TaskGraphConfig)
    seed: int = 0
    """Seeds Python, NumPy, torch and every environment layout."""
    total_steps: int
    """Environment steps of training (summed over sub-environments)."""
    eval_suite: str | None = None
    """Task suite (a `suites:` entry) evaluated during and after training; the run's main learning curve."""
    extra_eval_suites: tuple[str, ...] = ()
    """More suites of the same env, evaluated at the same points into RUN/eval/SUITE.csv each (e.g.
    longer or unseen formula shapes beside the main suite)."""
    eval_every: int = 50_000
    """Environment steps between evaluations."""
    eval_episodes: int = 20
    """Episodes per evaluation during training (tasks of the suite taken in turn)."""
    device: str = "cpu"
    """torch device: cpu or cuda."""
    agent: AgentConfig = field(default_factory=AgentConfig)
    """The low-level goal-conditioned learner."""
    explorer: ExplorerConfig = field(default_factory=ExplorerConfig)
    """The LTL explorer (§3.2, Algorithms 2 and 3): thresholds, sampling, LSPI, recombination, logging."""
    ltl2action: LTL2ActionConfig | None = None
    """Method ltl2action: PPO + R-GCN settings (None: LTL2Action's ZoneEnv defaults)."""
    gcrl: GCRLConfig | None = None
    """Method gcrl-ltl: reach-primitive SAC and run-time avoidance settings (None: the defaults)."""
    checkpoint_every: int = 50_000
    """Env steps per training chunk; each chunk starts with a seeded reset and ends with a checkpoint."""
    presets: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: MappingProxyType({}))
    """Named override sets (`ltlx train NAME --preset quick`): dotted key -> value, applied before --set."""

    def __post_init__(self) -> None:
        check_seed("seed", self.seed)
        if self.checkpoint_every < 1:
            raise ConfigError(f"checkpoint_every: must be >= 1, got {self.checkpoint_every}")
        if self.method not in METHODS:
            raise ConfigError(f"method: unknown method {self.method!r} (known: {', '.join(METHODS)})")
        if self.total_steps < 1:
            raise ConfigError(f"total_steps: must be >= 1, got {self.total_steps}")
        if self.eval_every < 1:
            raise ConfigError(f"eval_every: must be >= 1, got {self.eval_every}")
        if self.eval_episodes < 1:
            raise ConfigError(f"eval_episodes: must be >= 1, got {self.eval_episodes}")
        if not DEVICE_PATTERN.fullmatch(self.device):
            raise ConfigError(f"device: expected cpu, cuda or cuda:N (N a GPU index), got {self.device!r}")
        self._check_sections()
        if self.task_graph.exclusive:
            try:
                ENVS[self.env.name].exclusive_groups()
            except ValueError as err:
                raise ConfigError(f"task_graph.exclusive: {err}") from None
        if self.extra_eval_suites and self.eval_suite is None:
            raise ConfigError("extra_eval_suites: needs an eval_suite (the main learning curve) first")
        if len(set(self.eval_suites)) != len(self.eval_suites):
            raise ConfigError(f"extra_eval_suites: a suite is named twice in {list(self.eval_suites)}")

    @property
    def eval_suites(self) -> tuple[str, ...]:
        """Every suite evaluated during training, the main one first."""
        return () if self.eval_suite is None else (self.eval_suite, *self.extra_eval_suites)

    def _check_sections(self) -> None:
        used = METHOD_SECTIONS[self.method]
        defaults = {"agent": AgentConfig(), "explorer": ExplorerConfig(), "gcrl": None, "ltl2action": None}
        for section, default in defaults.items():
            if section not in used and getattr(self, section) != default:
                raise ConfigError(
                    f"{section}: method {self.method} does not use this section (it reads {', '.join(used)}); remove it"
                )
        if self.method == "gcrl-ltl":
            if self.agent.algo == "dqn":
                raise ConfigError("agent.algo: gcrl-ltl trains SAC reach primitives (continuous actions), not dqn")
            if self.agent.dqn != DQNConfig():
                raise ConfigError("agent.dqn: method gcrl-ltl trains SAC; remove the dqn settings")


@dataclass(frozen=True, kw_only=True, slots=True)
class SuiteTask:
    name: str
    """Task id, unique within its suite (the `task` column of evaluation CSVs)."""
    formula: str
    """Co-safe LTL in Spot syntax over the suite env's propositions."""
    layout_seed: int
    """`reset(seed=...)` of the episode: fixes the env layout."""

    def __post_init__(self) -> None:
        check_seed("layout_seed", self.layout_seed)


@dataclass(frozen=True, kw_only=True, slots=True)
class TaskSuite:
    name: str
    description: str
    env: str
    """Environment short name from the catalog."""
    gamma: float
    """Discount of the reported discounted return (0.998 for ZoneEnv, as in the paper's Figure 3)."""
    generator: str = ""
    """The command that regenerates this suite, if it was generated."""
    tasks: tuple[SuiteTask, ...]

    def __post_init__(self) -> None:
        _check_env("env", self.env)
        if not 0.0 < self.gamma <= 1.0:
            raise ConfigError(f"gamma: must be in (0, 1], got {self.gamma}")
        if not self.tasks:
            raise ConfigError("tasks: a suite needs at least one task")
        names = [t.name for t in self.tasks]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ConfigError(f"tasks: duplicate task name {duplicates[0]!r}")
