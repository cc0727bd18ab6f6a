"""The LTL explorer (§3.2, Figure 1): the high-level policy that proposes formulas to pursue.

`Explorer` owns the goal statistics, the seek/avoid GVFs, the stored concrete states, the edge
evaluator, the hypothesis sampler and its queue. The training loop (`ltlx.train.explore`) feeds
it every visited state (`observe`), every finished goal segment (`tracker.record_pursuit`), asks
it for a task whenever a sub-env needs one (`start_task`) and lets it refresh its judgements on a
schedule (`refresh`). It does no file I/O: resolved hypotheses are handed to `on_hypothesis`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np
import torch

from ltlx.agents.protocol import Learner
from ltlx.explorer.agent_values import FrozenFeatures, goal_values
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules
from ltlx.explorer.goal_stats import GoalTracker, condition, strengthen
from ltlx.explorer.hypotheses import Hypothesis, HypothesisQueue, HypothesisSampler, pick_best
from ltlx.explorer.lspi import FeatureMap, discretise, lspi_seek_avoid, state_values
from ltlx.explorer.plausibility import GvfSummary, PlausibilityRules, Verdict, judge
from ltlx.explorer.pursuit import Event, Pursuit, PursuitStep, stay_as_reach
from ltlx.explorer.recombination import recombine
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import Goal, GoalLayout
from ltlx.taskgraph.plan import EdgeWeight, shortest_path, unit_weight

HypothesisLog = Callable[[dict[str, Any]], None]


class HighLevel(Protocol):
    """A replacement for the explorer's own high level (hypotheses, queue, best first edge): it
    gives sub-env `env` its next `Task` at state (obs, label). Injected by baselines (Proto-goal
    RL's bandit, `ltlx.baselines.protogoal.bandit`); None keeps the LTL explorer's behaviour."""

    def start_task(self, explorer: Explorer, env: int, obs: np.ndarray, label: np.ndarray, rng: np.random.Generator, step: int) -> Task: ...


@dataclass
class Task:
    """One sub-env's current hypothesis and its pursuit."""

    hypothesis: Hypothesis
    """What is pursued; an injected high level may put its own record with the fields `_log`
    reads (Proto-goal RL's `GoalTarget`, with a single-goal pursuit)."""
    pursuit: Pursuit
    last: PursuitStep
    started: int
    obs: np.ndarray
    label: frozenset[str] = frozenset()
    steps: int = 0
    weigh: EdgeWeight = field(default=unit_weight)
    policy_goal: Goal | None = None
    """The goal handed to the low-level policy: the pursuit's edge goal, strengthened at the state
    where it was set (`strengthen_goals`); it changes only when the edge goal does."""
    next_policy_goal: Goal | None = None
    """What the low-level policy will pursue after `policy_goal` (`Explorer.next_policy_goal`),
    for a learner that `reads_next_goal`; None: none."""

    @property
    def goal(self) -> Goal | None:
        return self.policy_goal


@dataclass
class ActionSpec:
    """How LSPI indexes actions: `num_actions` discrete ones, or a Box of `box_dim` discretised."""

    num_actions: int | None = None
    box_dim: int | None = None
    scale: tuple[float, ...] | None = None
    """Box: the range per dimension the learner's commands span (`SACConfig.action_range`
    "responsive"); LSPI bins a / scale, so that its bins cover the commands given. None: [-1, 1]."""

    @classmethod
    def of_learner(cls, spec: Mapping[str, Any], num_actions: int | None = None) -> ActionSpec:
        """The actions of a learner with this `spec()`: discrete (`num_actions`), or a Box of its
        action_dim, binned on the scale its commands span (its `action_scale`, if it has one)."""
        if num_actions is not None:
            return cls(num_actions=num_actions)
        scale = spec.get("action_scale")
        return cls(box_dim=int(spec["action_dim"]), scale=None if scale is None else tuple(float(s) for s in scale))

    def indices(self, action: np.ndarray, bins: int) -> tuple[np.ndarray, int]:
        """LSPI's action index of each stored action (n, ...) and the number of indices: the
        discrete action itself, or a Box action's cell in a grid of `bins` per dimension."""
        if self.box_dim is None:
            return action.astype(np.int64).reshape(-1), int(self.num_actions or 1)
        box = action.reshape(len(action), -1)
        if self.scale is not None:
            box = box / np.asarray(self.scale)
        return discretise(box, bins), bins**self.box_dim


@dataclass
class _GvfFit:
    features: FrozenFeatures
    fmaps: tuple[FeatureMap, ...]
    """One per goal (all the same object unless lspi.features is critic-goal)."""
    goals: tuple[Goal, ...]
    w_seek: np.ndarray
    w_avoid: np.ndarray


def _hyp_record(h: Hypothesis) -> dict[str, Any]:
    return {
        "id": h.id, "formula": h.formula, "template": h.template, "step": h.step, "attempts": h.attempts,
        "pruned_edges": h.pruned_edges, "fallback": h.fallback,
        "goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g in h.goals],
    }  # fmt: skip


class Explorer:
    def __init__(
        self,
        *,
        config: ExplorerConfig,
        layout: GoalLayout,
        templates: tuple[str, ...],
        agent: Learner,
        actions: ActionSpec,
        on_hypothesis: HypothesisLog | None = None,
        high_level: HighLevel | None = None,
        exclusive: tuple[tuple[str, ...], ...] = (),
    ) -> None:
        """`exclusive`: the env's groups of propositions of which at most one holds at a time, for
        compiling hypotheses (`ltlx.taskgraph.build.exclusive_goal`); () reads Table 1's goals as they are."""
        self.config = config
        self.high_level = high_level
        self.layout = layout
        self.labels = LabelCodec(layout.propositions)
        self.agent = agent
        self.actions = actions
        self.on_hypothesis = on_hypothesis
        cfg = config
        self.tracker = GoalTracker(
            layout, count_mode=cfg.count_mode, success_window=cfg.success_window,
            evidence_memory=cfg.evidence_memory if cfg.evidence_strength > 0 else 0,
            precondition_window=cfg.precondition_window if cfg.precondition_rate > 0 else 0,
            context_counts=cfg.novelty == "from-state",
        )  # fmt: skip
        self.memory = StateMemory(layout.propositions, cfg.memory_per_label)
        self.rules, self.planning_rules = plausibility_rules(cfg)
        """The plausibility rules of training (hypotheses, their pursuit) and of the trained task
        policy's plans (`planning_evaluator`)."""
        self.evaluator = self._edge_evaluator()
        self._planning: EdgeEvaluator | None = None
        self.sampler = HypothesisSampler(
            layout=layout, templates=templates, novel_max=cfg.novel_max, l_max=cfg.l_max,
            max_resamples=cfg.max_resamples, use_cache=cfg.use_compile_cache, precondition_rate=cfg.precondition_rate,
            exclusive=exclusive,
        )  # fmt: skip
        self.queue = HypothesisQueue()
        self.summary: GvfSummary | None = None
        self.verdicts: dict[Goal, Verdict] = {}
        self.fit: _GvfFit | None = None
        self.next_id = 0
        self.last_lspi_step = -1
        self.sampled = 0
        self.timings = {"lspi_s": 0.0, "hypotheses_s": 0.0}
        self.refresh(0)

    # ---- experience --------------------------------------------------------------------------------

    def observe(self, obs: np.ndarray, labels: np.ndarray, previous: np.ndarray | None, rng: np.random.Generator) -> None:
        """Newly visited states (obs (N, ...), labels (N, P)); previous: the labels they came from (None: first states)."""
        self.tracker.observe(labels, previous)
        self.memory.add(obs, labels, rng)

    def epsilon_floor(self, labels: np.ndarray) -> np.ndarray | None:
        """float64 (N,): the least exploration ε for states labelled `labels` (N, P),
        min(1, c / √N(label)) with c = `config.label_count_epsilon`; None when c is 0."""
        c = self.config.label_count_epsilon
        if c == 0.0:
            return None
        return np.minimum(1.0, c / np.sqrt(np.maximum(self.tracker.label_visits(labels), 1)))

    # ---- judgements --------------------------------------------------------------------------------

    def lspi_due(self, step: int) -> bool:
        lspi = self.config.lspi
        return step >= lspi.warmup and (self.last_lspi_step < 0 or step - self.last_lspi_step >= lspi.every)

    def fit_gvfs(self, step: int, buffer: Any, rng: np.random.Generator) -> None:
        """`lspi.iterations` (2) LSPI iterations of V_seek and V_avoid for every tracked goal, on
        one batch of replay transitions; each goal gets its own feature map (critic-goal features)."""
        lspi = self.config.lspi
        if len(buffer) < 2:
            return
        tick = time.perf_counter()
        idx = buffer.sample_indices(lspi.samples, rng)
        obs, action, next_obs, label, terminal = buffer.fields_at(idx, "obs", "action", "next_obs", "label", "env_terminal")
        features = FrozenFeatures(self.agent, lspi.features)
        a_idx, num_actions = self.actions.indices(action, lspi.action_bins)
        achieved = self.tracker.achieved(label)
        goals = tuple(self.tracker.goals)
        shared = lspi.features != "critic-goal"
        fmaps, w_seek, w_avoid, v_seek, v_avoid = [], [], [], [], []
        embedded, embedded_next = features.embed(obs), features.embed(next_obs)
        for k, g in enumerate(goals):
            if shared and fmaps:
                fmap = fmaps[0]  # goal-independent features: ψ, ψ' of the first goal serve every goal
            else:
                vec = self.layout.encode(g)
                raw, raw_next = features.from_embedding(embedded, vec), features.from_embedding(embedded_next, vec)
                fmap = FeatureMap.fit(raw, lspi.feature_dim)
                psi, psi_next = fmap(raw), fmap(raw_next)
            ws, wa = lspi_seek_avoid(
                psi, a_idx, psi_next, achieved[:, k : k + 1], terminal, num_actions=num_actions, gamma=lspi.gamma,
                ridge=lspi.ridge, iterations=lspi.iterations,
            )  # fmt: skip
            fmaps.append(fmap)
            w_seek.append(ws[0])
            w_avoid.append(wa[0])
            v_seek.append(state_values(ws, psi)[:, 0])
            v_avoid.append(state_values(wa, psi)[:, 0])
        self.summary = GvfSummary.from_values(step, goals, np.stack(v_seek, axis=1), np.stack(v_avoid, axis=1), achieved.sum(axis=0))
        self.fit = _GvfFit(features, tuple(fmaps), goals, np.stack(w_seek), np.stack(w_avoid))
        self.last_lspi_step = step
        self.timings["lspi_s"] += time.perf_counter() - tick

    def _gvf_values(self, obs: np.ndarray, goal: Goal) -> np.ndarray | None:
        """LSPI's V_seek for an edge goal whose condition is a fitted goal's condition."""
        if self.fit is None:
            return None
        cond = condition(goal)
        for k, g in enumerate(self.fit.goals):
            if condition(g) == cond:
                psi = self.fit.fmaps[k](self.fit.features(obs, self.layout.encode(g)))
                return np.clip(state_values(self.fit.w_seek[k : k + 1], psi)[:, 0], 0.0, 1.0)
        return None

    def _edge_evaluator(self, planning: bool = False) -> EdgeEvaluator:
        """Training's edge evaluator, or (`planning`) the trained task policy's, which alone takes
        the evaluation-only `eval_last_resort` rule."""
        cfg = self.config
        return EdgeEvaluator(
            layout=self.layout,
            memory=self.memory,
            tracker=self.tracker,
            values=lambda obs, goals: goal_values(self.agent, obs, goals),
            rules=WeightRules(
                cfg.weight_rule, cfg.value_floor, cfg.states_per_node, cfg.current_state_first_edge, cfg.strengthen_goals,
                cfg.evidence_strength, cfg.evidence_pooling, cfg.relaxation_bound, cfg.event_observed,
                cfg.edge_observed, last_resort=planning and cfg.eval_last_resort,
            ),  # fmt: skip
            gvf_values=self._gvf_values if cfg.edge_values == "lspi" else None,
        )

    def planning_evaluator(self) -> EdgeEvaluator:
        """The edge values the trained task policy plans with: training's own evaluator, or, where
        `eval_mastered_controllable` judges plausibility otherwise, one of its own on the same
        statistics (rebuilt after every refresh, so training never sees its verdicts); likewise
        where `eval_last_resort` plans over goals pruned on no evidence."""
        if self.planning_rules == self.rules and not self.config.eval_last_resort:
            return self.evaluator
        if self._planning is None:
            self._planning = self._edge_evaluator(planning=True)
            self._planning.refresh(judge(self.tracker, self.summary, self.planning_rules))
        return self._planning

    def reconfigure(self, config: ExplorerConfig) -> None:
        """Judge plausibility by `config`'s rules from now on (an evaluation under other rules)."""
        self.config = config
        self.rules, self.planning_rules = plausibility_rules(config)
        self.refresh_verdicts_only()

    def refresh(self, step: int) -> None:
        """Re-judge plausibility, recombine mastered goals, drop cached edge values."""
        cfg = self.config
        self._planning = None
        self.verdicts = judge(self.tracker, self.summary, self.rules)
        if cfg.recombination.enabled:
            added = recombine(
                self.tracker, tau_mastered=cfg.tau_mastered, min_attempts=cfg.min_attempts,
                max_literals=cfg.recombination.max_literals, max_tracked=cfg.recombination.max_tracked,
                verdicts=self.verdicts,
            )  # fmt: skip
            if added:
                self.verdicts = judge(self.tracker, self.summary, self.rules)
        self.evaluator.refresh(self.verdicts)

    def plausible_goals(self) -> list[Goal]:
        return [g for g, v in self.verdicts.items() if v.plausible]

    # ---- tasks -------------------------------------------------------------------------------------

    def _log(self, h: Hypothesis | Any, *, step: int, pursued: bool, outcome: str, env: int = -1, steps: int = 0, replans: int = 0) -> None:
        if self.on_hypothesis is None:
            return
        self.on_hypothesis({
            "step_sampled": h.step, "step_resolved": step, "id": h.id, "formula": h.formula, "template": h.template,
            "goals": " ; ".join(str(g) for g in h.goals), "num_goals": len(h.goals), "nodes": h.nodes,
            "edges": h.edges, "pruned_edges": h.pruned_edges, "attempts": h.attempts, "fallback": int(h.fallback),
            "pursued": int(pursued), "env": env, "outcome": outcome, "satisfied": int(outcome == "accepted"),
            "steps": steps, "replans": replans,
        })  # fmt: skip

    def _draw(self, count: int, rng: np.random.Generator, step: int, here: np.ndarray | None = None) -> list[Hypothesis]:
        """Up to `count` new hypotheses (fewer if sampling finds none), drawn by the novelty at
        label `here` (None: the global novelty)."""
        tick = time.perf_counter()
        drawn: list[Hypothesis] = []
        for _ in range(count):
            hyp, _ = self.sampler.sample(self.tracker, self.verdicts, self.evaluator, rng, step=step, hyp_id=self.next_id, here=here)
            if hyp is None:
                break
            self.next_id += 1
            self.sampled += 1
            drawn.append(hyp)
        self.timings["hypotheses_s"] += time.perf_counter() - tick
        return drawn

    def _candidates(self, label: np.ndarray, rng: np.random.Generator, step: int) -> list[Hypothesis]:
        """The queue_pick hypotheses a task is picked from: drawn for this state's label
        (novelty from-state), else taken from the shared queue, refilled when it runs low."""
        cfg = self.config
        if cfg.novelty == "from-state":
            return self._draw(cfg.queue_pick, rng, step, here=np.asarray(label, dtype=bool))
        if len(self.queue) < cfg.queue_pick:
            for hyp in self._draw(cfg.queue_refill, rng, step):
                self.queue.push(hyp)
        return self.queue.take(cfg.queue_pick)

    def first_edge_value(self, h: Hypothesis, obs: np.ndarray, label: frozenset[str]) -> float | None:
        """Value of the first planned edge of `h` from the current state (None: no plan, or done already)."""
        a, g = h.compiled.automaton, h.compiled.task_graph
        node = a.step(a.initial, label)
        if node in g.goal_nodes or node in g.rejecting:
            return None
        ann = self.evaluator.annotate(h.compiled, (node, obs), label)
        plan = shortest_path(g, node, ann.weight)
        if plan is None or not plan.steps:
            return None
        first = plan.steps[0]
        info = ann.info(first.src, first.dst, first.goal)
        return None if info is None else info.value

    def pick_score(self, h: Hypothesis, obs: np.ndarray, label: frozenset[str]) -> float | None:
        """What `pick_best` ranks `h` by under `pick_rule`: its first edge's value v, or
        v · Σ u(g) over its goals, u with the novelty that drew them (None: no plan, or done already)."""
        v = self.first_edge_value(h, obs, label)
        if v is None or self.config.pick_rule == "first-edge":
            return v
        here = self.config.novelty == "from-state"
        return v * hypothesis_utility(h, self.tracker, self.tracker.utility_at(self.labels.row(label)) if here else None)

    def start_task(self, env: int, obs: np.ndarray, label: np.ndarray, rng: np.random.Generator, step: int) -> Task:
        """Pick the next hypothesis for sub-env `env` at state (obs, label) and start pursuing it
        (or let the injected high level pick the task)."""
        if self.high_level is not None:
            return self.high_level.start_task(self, env, obs, label, rng, step)
        cfg = self.config
        names = self.labels.names(label)
        for _ in range(3):
            candidates = self._candidates(label, rng, step)
            if not candidates:
                break
            tick = time.perf_counter()
            best = pick_best(candidates, lambda h: self.pick_score(h, obs, names))
            self.timings["hypotheses_s"] += time.perf_counter() - tick
            for i, h in enumerate(candidates):
                if i == best:
                    continue
                if cfg.return_unpicked and cfg.novelty == "global":  # drawn for this state only otherwise
                    self.queue.push(h)
                else:
                    self._log(h, step=step, pursued=False, outcome="unpicked")
            if best is None:
                continue
            task = self._begin(candidates[best], env, obs, names, step, weighted=True)
            if task is not None:
                return task
        fallback = self.sampler.fallback(label, rng, step=step, hyp_id=self.next_id)
        self.next_id += 1
        task = self._begin(fallback, env, obs, names, step, weighted=False)
        if task is None:
            raise RuntimeError(f"the fallback hypothesis {fallback.formula!r} ended at once")
        return task

    def _begin(self, h: Hypothesis, env: int, obs: np.ndarray, names: frozenset[str], step: int, *, weighted: bool) -> Task | None:
        pursuit = Pursuit(h.compiled, edge_step_budget=self.config.edge_step_budget, exclude_deviations=self.config.exclude_deviations)
        task = Task(hypothesis=h, pursuit=pursuit, last=None, started=step, obs=obs, label=names)  # type: ignore[arg-type]
        if weighted:
            task.weigh = self.evaluator.weigher(h.compiled, lambda: (pursuit.node, task.obs, task.label, task.steps))
        task.last = pursuit.reset(names, task.weigh)
        if task.last.done:
            self._log(h, step=step, pursued=True, outcome=task.last.event.value, env=env)
            return None
        task.policy_goal = self.policy_goal(task.last.goal, names)
        task.next_policy_goal = self.next_policy_goal(pursuit, task.last, task.policy_goal, names, task.weigh)
        return task

    def new_hypothesis_id(self) -> int:
        """The id of a task record an injected high level starts (Proto-goal RL's `GoalTarget`),
        counted as sampled like the explorer's own hypotheses."""
        hyp_id = self.next_id
        self.next_id += 1
        self.sampled += 1
        return hyp_id

    def policy_goal(self, goal: Goal | None, label: frozenset[str]) -> Goal | None:
        """What the low-level policy pursues for edge goal `goal` at a state labelled `label`."""
        if goal is None or not self.config.strengthen_goals:
            return goal
        return strengthen(goal, label, self.layout.space)

    def next_policy_goal(
        self, pursuit: Pursuit, step: PursuitStep, goal: Goal | None, label: frozenset[str], weigh: EdgeWeight = unit_weight
    ) -> Goal | None:  # fmt: skip
        """What the low-level policy will pursue once `goal` (the policy goal of the pursuit's
        `step`, set at `label`) is achieved, for a learner that `reads_next_goal`: the pursuit's
        `upcoming` step at the label `goal` most likely ends at (the one seen most often among
        those that satisfy it; else `label` with `goal`'s reach literals made true), strengthened
        there, a stay's in the form `stay_goal` says. None after a plan's last edge, during a
        stay, for a learner that reads no next goal, and with `next_goal` false."""
        if goal is None or step.stay or not self.config.next_goal or not self.agent.reads_next_goal:
            return None
        arrival = self.tracker.likeliest_label(goal)
        if arrival is None:
            arrival = frozenset((set(label) | {p for p, v in goal.reach if v}) - {p for p, v in goal.reach if not v})
        upcoming = pursuit.upcoming(arrival, weigh)
        if upcoming is None:
            return None
        if upcoming.stay and self.config.stay_goal == "reach":
            return stay_as_reach(upcoming.goal)
        return self.policy_goal(upcoming.goal, arrival)

    def advance(self, task: Task, obs: np.ndarray, label: np.ndarray) -> PursuitStep:
        """Feed the label of the state just reached (obs) to the task's pursuit."""
        previous = task.last.goal
        task.obs = obs
        task.label = self.labels.names(label)
        task.steps += 1
        task.last = task.pursuit.step(task.label, task.weigh)
        if task.last.goal != previous or task.last.event in (Event.EDGE_DONE, Event.OFF_PLAN, Event.TIMEOUT):
            task.policy_goal = self.policy_goal(task.last.goal, task.label)
            task.next_policy_goal = self.next_policy_goal(task.pursuit, task.last, task.policy_goal, task.label, task.weigh)
        return task.last

    def end_task(self, task: Task, env: int, outcome: str, step: int) -> None:
        self._log(task.hypothesis, step=step, pursued=True, outcome=outcome, env=env, steps=task.steps, replans=task.pursuit.replans)

    def flush_queue(self, step: int) -> None:
        """Log the hypotheses still queued (end of training)."""
        for h in self.queue.take(len(self.queue)):
            self._log(h, step=step, pursued=False, outcome="queued")

    # ---- checkpointing -----------------------------------------------------------------------------

    def state_dict(self, *, with_queue: bool = True) -> dict[str, Any]:
        state: dict[str, Any] = {
            "tracker": self.tracker.state_dict(),
            "memory": self.memory.state_dict(),
            "next_id": self.next_id,
            "last_lspi_step": self.last_lspi_step,
            "sampled": self.sampled,
            "sampler": [self.sampler.attempts_total, self.sampler.compile_failures],
            "timings": dict(self.timings),
            "queue": [_hyp_record(h) for h in self.queue.items] if with_queue else [],
        }
        if self.summary is not None:
            goals = list(self.summary.reach_value)
            state["summary"] = {
                "step": self.summary.step,
                "goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g in goals],
                "reach_value": [self.summary.reach_value[g] for g in goals],
                "seek_mean": [self.summary.seek_mean[g] for g in goals],
                "forced_mean": [self.summary.forced_mean[g] for g in goals],
                "positives": [self.summary.positives[g] for g in goals] if self.summary.positives else [],
            }
        if self.fit is not None:
            state["fit"] = {
                "features": self.fit.features.state_dict(),
                "means": [torch.from_numpy(f.mean) for f in self.fit.fmaps],
                "projections": [torch.from_numpy(f.projection) for f in self.fit.fmaps],
                "goals": [[list(map(list, g.reach)), list(map(list, g.maintain))] for g in self.fit.goals],
                "w_seek": torch.from_numpy(self.fit.w_seek),
                "w_avoid": torch.from_numpy(self.fit.w_avoid),
            }
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.tracker.load_state_dict(state["tracker"])
        self.memory.load_state_dict(state["memory"])
        self.next_id = int(state["next_id"])
        self.last_lspi_step = int(state["last_lspi_step"])
        self.sampled = int(state["sampled"])
        self.sampler.attempts_total, self.sampler.compile_failures = (int(x) for x in state["sampler"])
        self.timings = {k: float(v) for k, v in state["timings"].items()}
        self.queue = HypothesisQueue()
        for r in state["queue"]:
            goals = tuple(_goal(x) for x in r["goals"])
            compiled = self.sampler.compile(r["formula"])
            self.queue.push(Hypothesis(
                id=int(r["id"]), formula=r["formula"], template=r["template"], goals=goals, compiled=compiled,
                step=int(r["step"]), attempts=int(r["attempts"]), pruned_edges=int(r["pruned_edges"]), fallback=bool(r["fallback"]),
            ))  # fmt: skip
        self.summary = None
        if "summary" in state:
            s = state["summary"]
            goals = [_goal(x) for x in s["goals"]]
            self.summary = GvfSummary(
                step=int(s["step"]),
                reach_value=dict(zip(goals, map(float, s["reach_value"]), strict=True)),
                seek_mean=dict(zip(goals, map(float, s["seek_mean"]), strict=True)),
                forced_mean=dict(zip(goals, map(float, s["forced_mean"]), strict=True)),
                # checkpoints written before positives were counted judge every goal, as they did
                positives=dict(zip(goals, map(int, s["positives"]), strict=True)) if s.get("positives") else {},
            )
        self.fit = None
        if "fit" in state:
            f = state["fit"]
            features = FrozenFeatures(self.agent, self.config.lspi.features)
            features.load_state_dict(f["features"])
            self.fit = _GvfFit(
                features=features,
                fmaps=tuple(FeatureMap(mean=m.numpy(), projection=p.numpy()) for m, p in zip(f["means"], f["projections"], strict=True)),
                goals=tuple(_goal(x) for x in f["goals"]),
                w_seek=f["w_seek"].numpy(),
                w_avoid=f["w_avoid"].numpy(),
            )
        self.refresh_verdicts_only()

    def refresh_verdicts_only(self) -> None:
        """Re-judge without recombining (after loading a checkpoint or policy)."""
        self._planning = None
        self.verdicts = judge(self.tracker, self.summary, self.rules)
        self.evaluator.refresh(self.verdicts)


def hypothesis_utility(h: Hypothesis, tracker: GoalTracker, utility: np.ndarray | None = None) -> float:
    """Σ u(g) = R(g) + novel(g) over the hypothesis's goals (a goal no longer tracked counts 0);
    utility: u per tracked goal (None: `tracker.utility()`, the global novelty)."""
    u = tracker.utility() if utility is None else utility
    return float(sum(max(u[tracker.index(g)], 0.0) for g in h.goals if g in tracker))


def plausibility_rules(cfg: ExplorerConfig) -> tuple[PlausibilityRules, PlausibilityRules]:
    """(training's rules, the trained task policy's planning rules) from the explorer settings."""
    training = PlausibilityRules(
        cfg.tau_reachable, cfg.tau_controllable, cfg.controllable_rule, cfg.passive_fraction,
        mastered_controllable=cfg.mastered_controllable, min_attempts=cfg.min_attempts,
        tau_proven=cfg.tau_mastered if cfg.tau_proven is None else cfg.tau_proven, min_positives=cfg.lspi.min_positives,
    )  # fmt: skip
    if cfg.eval_mastered_controllable is None:
        return training, training
    return training, replace(training, mastered_controllable=cfg.eval_mastered_controllable)


def _goal(record: list[Any]) -> Goal:
    reach, maintain = record
    return Goal.of(reach=[(str(p), bool(v)) for p, v in reach], maintain=[(str(p), bool(v)) for p, v in maintain])
