"""GCRL-LTL's test-time policy (`TaskPolicy`) and the loader for trained runs (settings: `config.py`).

Training (ltlx/train/gcrl.py) learns one goal-conditioned policy for reaching each proposition,
without LTL: goals are reach(p) only (GoalSpace.REACH, a one-hot goal vector), reward 1 on
reaching p. At test time, per episode (spec baselines.md §2.2, §2.5, §2.6):

1. **Value map, once, from the initial observation**: V(s0, p) for every proposition p.
2. **Plan** over ltlx's task graph with the paper's intended value-based edge costs,
   cost(edge) = −log V(s0, p) for an edge goal reach(p ∧ !q …) ∧ maintain(!z …) (GCRL-LTL's released
   code makes every cost 0; spec §2.2). Goals of any other shape (reach of several or of
   negated propositions, maintain of a positive one) are not pursuable by a reach-only policy
   and cost ∞ (`pursued_proposition`). The pairwise GCVF is not used (nor by the released planner); the `Pursuit`
   controller pursues the plan goal by goal and replans from the same value map when the
   automaton moves off plan.
   **Büchi loops** (infinite-horizon tasks, spec §2.2 steps 5–6): the plan is a lasso — a prefix
   to an accepting node and a loop through it — minimising prefix + OMEGA × loop with OMEGA = 5
   (`GCRLConfig.omega`; `ltlx.taskgraph.plan.lasso_path`, the planner ltlx's own method uses with
   its weights), and the `Pursuit` follows the loop round and round. GCRL-LTL assumes at most one
   proposition holds at a time (spec §2.2 step 2) and bypasses the automaton's transitions that
   reach no proposition; here an edge the automaton takes by itself under that assumption costs 0
   (`ltlx.taskgraph.forced.ForcedEdges`: from the current label, or on every label its source
   can be entered with). Staying in an accepting node (FG a) costs 0 where a holds, ∞ elsewhere,
   and is pursued as reach(a), GCRL-LTL's kept accepting self-loop. *Deviation:* GCRL-LTL decides
   bypasses by counting the positive propositions of ltl2ba's labels; the label check is the same
   assumption applied to ltlx's task graph. Co-safe tasks are planned exactly as before.
3. **Act** toward the current goal's proposition; the goal's maintain(!z) literals are its avoid
   set, handled by the avoidance rule (`avoidance.threat` / `avoidance.blend`).

V(s, g) = min(Q1, Q2)(s, g, π_det(s, g)) from the SAC critic (the shared learner, instead of
GCRL-LTL's PPO critic; see README). With reward 1 and discount γ, V ≈ γ^(steps to reach), so
the 0.85 threshold keeps its meaning only at GCRL-LTL's γ = 0.998; that is the default here.
"""

from __future__ import annotations

import functools
import json
import math
import operator
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlx.agents.config import SACConfig
from ltlx.agents.protocol import Learner
from ltlx.agents.sac import make_sac
from ltlx.baselines.gcrl.avoidance import blend, candidate_actions, threat
from ltlx.baselines.gcrl.config import OMEGA, GCRLConfig
from ltlx.run_files import RUN_CHECKPOINT_FORMAT as CHECKPOINT_FORMAT
from ltlx.run_files import read_run_file, rebuilding
from ltlx.explorer.pursuit import Pursuit, PursuitStep
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace
from ltlx.taskgraph.forced import ForcedEdges, single_proposition_labels, with_forced_edges
from ltlx.taskgraph.model import TaskEdge
from ltlx.taskgraph.plan import lasso_path

CHECKPOINT_NAME = "checkpoint.pt"
# The run engine's checkpoint layout, ltlx.train.checkpoint.FORMAT (train is a layer above this one).
META_NAME = "gcrl.json"


def reach_layout(propositions: Sequence[str]) -> GoalLayout:
    """One-hot reach(p) goals over the env's sorted propositions."""
    return GoalLayout(tuple(sorted(propositions)), GoalSpace.REACH)


def pursued_proposition(goal: Goal) -> str | None:
    """p for a goal reach(p ∧ !q …) ∧ maintain(!z …); None for goals a reach-only policy cannot pursue.

    As GCRL-LTL's edge filter (spec §2.2 step 2), a reach cube with exactly one positive
    proposition is simplified to that proposition (negative reach literals are dropped: in
    ZoneEnv the robot is in at most one zone at a time); cubes with several or no positive
    propositions, and positive maintain literals, are not pursuable.
    """
    positive = [p for p, v in goal.reach if v]
    if len(positive) != 1 or any(v for _, v in goal.maintain):
        return None
    return positive[0]


def avoid_set(goal: Goal) -> tuple[str, ...]:
    return tuple(p for p, v in goal.maintain if not v)


def stay_proposition(goal: Goal) -> str | None:
    """The proposition a stay goal keeps (its one positive maintain literal), pursued as reach(p)."""
    positive = [p for p, v in goal.maintain if v]
    return positive[0] if len(positive) == 1 and not goal.reach else None


class ValueCritic:
    """V(s, p) and Q(s, c_k, p) over candidate actions, from a goal-conditioned SAC agent."""

    def __init__(self, agent: Learner, layout: GoalLayout, action_dim: int) -> None:
        self.agent, self.layout = agent, layout
        self.candidates = candidate_actions(action_dim)
        self._one_hot = {p: layout.encode(Goal.of(reach={p: True})) for p in layout.propositions}

    def values(self, obs: np.ndarray, props: Sequence[str]) -> np.ndarray:
        """V(obs_k, props_k) for paired rows (K,)."""
        return self.agent.value(np.asarray(obs, dtype=np.float32), np.stack([self._one_hot[p] for p in props]))

    def candidate_q(self, obs_row: np.ndarray, prop: str) -> np.ndarray:
        """Q(s, c_k, p) for every candidate action c_k (K,)."""
        k = len(self.candidates)
        obs = np.repeat(np.asarray(obs_row, dtype=np.float32)[None], k, 0)
        return self.agent.action_value(obs, np.repeat(self._one_hot[prop][None], k, 0), self.candidates)

    def greedy(self, obs: np.ndarray, props: Sequence[str]) -> np.ndarray:
        """π's mean action for goal reach(props_k) at obs_k."""
        return self.agent.act(np.asarray(obs, dtype=np.float32), np.stack([self._one_hot[p] for p in props]), explore=False, step=0)


class GCRLTaskPolicy:
    """`TaskPolicy` of the evaluation protocol (structural): reset(i, compiled, obs_i, label_i), act(obs, labels)."""

    method = "gcrl-ltl"

    def __init__(self, critic: ValueCritic, config: GCRLConfig, *, action_low: np.ndarray, action_high: np.ndarray, env_step: int, seed: int, run: str) -> None:
        self.critic, self.config = critic, config
        self.propositions = critic.layout.propositions
        self.labels = LabelCodec(self.propositions)
        self.low, self.high = np.asarray(action_low, np.float32), np.asarray(action_high, np.float32)
        self.env_step, self.seed, self.run = env_step, seed, run
        self.pursuits: dict[int, Pursuit] = {}
        self.steps: dict[int, PursuitStep] = {}
        self.value_maps: dict[int, dict[str, float]] = {}
        self.weighs: dict[int, Any] = {}
        self.label_now: dict[int, frozenset[str]] = {}
        self._fresh: set[int] = set()

    def _weigh(self, i: int, compiled: CompiledFormula):  # noqa: ANN202 - an EdgeWeight closure over env i's value map
        values = self.value_maps[i]
        forced = ForcedEdges(compiled, single_proposition_labels(self.propositions)) if compiled.task_graph.infinite else None

        def weigh(edge: TaskEdge, goal: Goal) -> float:
            p = pursued_proposition(goal)
            if p is None or p not in values:
                return math.inf
            return -math.log(min(max(values[p], self.config.min_value), 1.0))

        return with_forced_edges(forced, weigh, lambda: (self.pursuits[i].node, self.label_now[i]))

    def reset(self, i: int, compiled: CompiledFormula, obs_i: Any, label_i: Any) -> None:
        row = np.asarray(obs_i, dtype=np.float32)[None]
        v = self.critic.values(np.repeat(row, len(self.propositions), 0), self.propositions)
        self.value_maps[i] = {p: float(x) for p, x in zip(self.propositions, v, strict=True)}
        planner = functools.partial(lasso_path, loop_weight=self.config.omega) if compiled.task_graph.infinite else None
        self.pursuits[i] = Pursuit(compiled, edge_step_budget=self.config.edge_step_budget, planner=planner)
        self.weighs[i] = self._weigh(i, compiled)
        self.label_now[i] = frozenset(self.labels.read(label_i))
        self.steps[i] = self.pursuits[i].reset(self.label_now[i], self.weighs[i])
        self._fresh.add(i)

    @staticmethod
    def target(goal: Goal | None) -> str | None:
        """The proposition the reach policy pursues for `goal` (a stay's kept one included)."""
        if goal is None:
            return None
        return pursued_proposition(goal) or stay_proposition(goal)

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Labels are those of `obs`; the first call after reset(i) skips env i's, which reset already read."""
        n = len(obs)
        actions = np.zeros((n, len(self.low)), dtype=np.float32)
        active: list[int] = []
        for i in range(n):
            if i not in self.pursuits:
                raise RuntimeError(f"act() before reset() for sub-env {i}")
            if i in self._fresh:
                self._fresh.discard(i)
            elif not self.steps[i].done:
                self.label_now[i] = frozenset(self.labels.read(labels[i]))
                self.steps[i] = self.pursuits[i].step(self.label_now[i], self.weighs[i])
            if not self.steps[i].done and self.target(self.steps[i].goal) is not None:
                active.append(i)
        if not active:
            return actions
        goals = [self.target(self.steps[i].goal) for i in active]
        greedy = self.critic.greedy(obs[active], goals)  # type: ignore[arg-type]
        for row, (i, g) in enumerate(zip(active, goals, strict=True)):
            actions[i] = np.clip(greedy[row], self.low, self.high)
            avoid = [z for z in avoid_set(self.steps[i].goal) if z in self.propositions]  # type: ignore[arg-type]
            if not avoid:
                continue
            pair_obs = np.repeat(np.asarray(obs[i], dtype=np.float32)[None], len(avoid) + 1, 0)
            v = self.critic.values(pair_obs, [g, *avoid])  # type: ignore[list-item]
            z_star = threat(float(v[0]), dict(zip(avoid, map(float, v[1:]), strict=True)), self.config.value_threshold)
            if z_star is not None:
                actions[i] = blend(
                    self.critic.candidate_q(obs[i], g), self.critic.candidate_q(obs[i], z_star),  # type: ignore[arg-type]
                    self.critic.candidates, self.low, self.high, self.config.blend_weights,
                )  # fmt: skip
        return actions


def write_metadata(
    run_dir: Path, *, obs_dim: int, action_low: np.ndarray, action_high: np.ndarray, propositions: Sequence[str],
    config: GCRLConfig, sac: SACConfig, seed: int,
) -> dict[str, Any]:
    """What `load_task_policy` needs besides the checkpoint's weights (JSON)."""
    return {
        "obs_dim": obs_dim,
        "action_low": [float(x) for x in action_low],
        "action_high": [float(x) for x in action_high],
        "propositions": list(propositions),
        "seed": seed,
        "sac": {f: getattr(sac, f) for f in sac.__dataclass_fields__},
        "value_threshold": config.value_threshold,
        "blend_weights": list(config.blend_weights),
        "min_value": config.min_value,
        "edge_step_budget": config.edge_step_budget,
        "omega": config.omega,
    }


def load_task_policy(run_dir: str | Path, device: str | torch.device = "cpu") -> GCRLTaskPolicy:
    """The test-time policy of a trained `gcrl-ltl` run (its latest checkpoint); RunFileError if
    its metadata or its checkpoint is damaged or not this run's."""
    run_dir = Path(run_dir)
    meta_path, ckpt_path = run_dir / META_NAME, run_dir / CHECKPOINT_NAME
    if not meta_path.is_file():
        raise FileNotFoundError(f"{meta_path} does not exist: is {run_dir} a gcrl-ltl run that reached a checkpoint?")
    with rebuilding(meta_path, "a gcrl-ltl metadata file (JSON)"):
        meta = json.loads(meta_path.read_bytes(), parse_constant=_finite_only)
        sac_fields = dict(meta["sac"])
        sac_fields["hidden"] = tuple(sac_fields["hidden"])
        sac = SACConfig(**sac_fields)
        config = GCRLConfig(
            value_threshold=meta["value_threshold"], blend_weights=tuple(meta["blend_weights"]),
            min_value=meta["min_value"], edge_step_budget=meta["edge_step_budget"],
            omega=meta.get("omega", OMEGA),  # metadata without it: GCRL-LTL's OMEGA
        )  # fmt: skip
        layout = reach_layout(meta["propositions"])
        action_low, action_high = np.array(meta["action_low"], dtype=float), np.array(meta["action_high"], dtype=float)
        seed = operator.index(meta["seed"])
        agent = make_sac(meta["obs_dim"], layout.dim, len(action_low), sac, device=device)
    ckpt = read_run_file(ckpt_path, device, expected=CHECKPOINT_FORMAT)
    with rebuilding(ckpt_path, f"an {CHECKPOINT_FORMAT} checkpoint matching {meta_path}"):
        agent.load_state_dict(ckpt["agent"])
        env_step = operator.index(ckpt["loop"]["step"])
    critic = ValueCritic(agent, layout, len(action_low))
    return GCRLTaskPolicy(critic, config, action_low=action_low, action_high=action_high, env_step=env_step, seed=seed, run=run_dir.name)


def _finite_only(constant: str) -> float:
    """JSON's NaN and Infinity extensions: never written by `write_metadata`, and no threshold or weight."""
    raise ValueError(f"{constant} is not a finite number")
