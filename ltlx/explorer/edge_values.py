"""Edge values and weights of a task graph (§3.2 "Estimating edge weights", Algorithm 2).

    v(n, n′) = E_{s ~ S(l_n(n))} [ V_seek(s, l_e(n, n′)) ]

S(l_n(n)) are stored concrete states whose label satisfies the node's formula l_n(n) (any cube of
its DNF): a `StateMemory` keeps a reservoir of observations per observed label pattern, and the
expectation averages up to `states_per_node` of them (the initial node's l_n is `true`, so all
patterns count). l_e(e) is a disjunction of goals; each goal gets its own value and weight and the
planner uses the cheapest (`ltlx.taskgraph.plan.shortest_path`).

Pruning: a goal that is implausible (`ltlx.explorer.plausibility.edge_goal_failure`) gets weight
∞; an edge all of whose goals are implausible is pruned, and so are the nodes no longer reachable
from the initial node. Weights: −log v (`weight_rule: value`) or −log(v + u) with
u = R(g) + novel(g) (`value+utility`, Algorithm 2), the argument clipped to [value_floor, 1].

V_seek(s, g) comes from the low-level critic for any conjunctive goal (`edge_values: critic`), or
from the LSPI GVF of a tracked goal with the same condition where one exists (`lspi`).
With `evidence_strength` s > 0, each state's V_seek is a Beta prior worth s pursuits, updated with
the pursuit record of the goal pursued from that state's label pattern (`evidence_posterior`):
V_seek can read 1.0 for a goal that thousands of pursuits never reached, the record cannot. With
`evidence_pooling`, the prior of a pattern's record is V_seek already updated with the goal's
record over every start pattern, so a pattern pursued from a few times still hears of the rest.
With `relaxation_bound`, a goal's value at a state is at most that of each of its reach literals
sought alone there (a conjunction cannot be likelier than its parts). With `event_observed`, a
goal's value is 0 at a state where one of its reach literals is false and no observed transition
has ever made it true, and the goal is pruned where every state it is valued at asks for such an
event (the agent's current state, for the first edge).
Values are cached per (l_n(n), goal) until `refresh` (called whenever the critic or the
plausibility verdicts change).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from ltlx.automaton.model import cube_holds
from ltlx.explorer.goal_stats import GoalTracker, pattern_codes, strengthen, sub_goal
from ltlx.ltl.labels import LabelCodec
from ltlx.explorer.plausibility import Verdict, edge_goal_failure
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.goals import Goal, GoalLayout
from ltlx.taskgraph.model import TaskEdge, TaskNode
from ltlx.taskgraph.plan import Plan, shortest_path
from ltlx.types import Cube

ValueFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(obs (n, ...), goal vectors (n, dim)) -> V_seek (n,) in [0, 1]."""
GoalValueFn = Callable[[np.ndarray, Goal], "np.ndarray | None"]
"""(obs (n, ...), goal) -> V_seek (n,), or None when there is no such GVF."""


class StateMemory:
    """A bounded reservoir of observations per observed label pattern (bit code over propositions)."""

    def __init__(self, propositions: tuple[str, ...], per_label: int) -> None:
        self.propositions = propositions
        self._codec = LabelCodec(propositions)
        self.per_label = per_label
        self.states: dict[int, list[np.ndarray]] = {}
        self.seen: dict[int, int] = {}

    def add(self, obs: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> None:
        codes = np.asarray(labels, dtype=np.int64) @ (1 << np.arange(len(self.propositions), dtype=np.int64))
        for row, code in enumerate(codes.tolist()):
            n = self.seen.get(code, 0) + 1
            self.seen[code] = n
            store = self.states.setdefault(code, [])
            if len(store) < self.per_label:
                store.append(np.array(obs[row]))
            else:
                j = int(rng.integers(n))
                if j < self.per_label:
                    store[j] = np.array(obs[row])

    def label_of(self, code: int) -> frozenset[str]:
        return self._codec.decode(code)

    def states_for(self, cubes: tuple[Cube, ...], limit: int) -> np.ndarray | None:
        """Up to `limit` stored observations whose label satisfies one of `cubes` (None if none)."""
        found = self.labelled_states_for(cubes, limit)
        return None if found is None else found[0]

    def labelled_states_for(self, cubes: tuple[Cube, ...], limit: int) -> tuple[np.ndarray, list[frozenset[str]]] | None:
        """Like `states_for`, with each state's label."""
        chosen = [
            (s, code) for code in sorted(self.states) if any(cube_holds(c, self.label_of(code)) for c in cubes)
            for s in self.states[code]
        ]  # fmt: skip
        if not chosen:
            return None
        if len(chosen) > limit:  # evenly spaced, so every pattern keeps its share
            chosen = [chosen[i] for i in np.linspace(0, len(chosen) - 1, limit).round().astype(int)]
        return np.stack([s for s, _ in chosen]), [self.label_of(c) for _, c in chosen]

    def state_dict(self) -> dict[str, Any]:
        codes = sorted(self.states)
        return {
            "codes": codes,
            "states": [torch.from_numpy(np.stack(self.states[c])) for c in codes],
            "seen": [self.seen[c] for c in codes],
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.states = {int(c): [np.array(x) for x in s.numpy()] for c, s in zip(state["codes"], state["states"], strict=True)}
        self.seen = {int(c): int(n) for c, n in zip(state["codes"], state["seen"], strict=True)}


@dataclass(frozen=True, slots=True)
class EdgeGoalInfo:
    src: int
    dst: int
    goal: Goal
    value: float
    """v(n, n′) for this goal (NaN when pruned or a violation edge)."""
    weight: float
    """−log v (or −log(v + u)); math.inf when pruned."""
    pruned: str
    """Why this goal cannot be planned on ('' if it can)."""
    states: int
    """How many concrete states the value averages (0: none stored; the value is then value_floor)."""


@dataclass(frozen=True, slots=True)
class Annotation:
    """A task graph with every edge goal valued, weighted, or pruned."""

    compiled: CompiledFormula
    goals: tuple[EdgeGoalInfo, ...]
    reachable_nodes: frozenset[int]
    """Nodes reachable from the initial node over unpruned edges."""
    plan: Plan | None
    """The cheapest path from the initial node to a goal node (None if pruning left none)."""
    _by_key: dict[tuple[int, int, Goal], EdgeGoalInfo] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_key", {(i.src, i.dst, i.goal): i for i in self.goals})

    def info(self, src: int, dst: int, goal: Goal) -> EdgeGoalInfo | None:
        return self._by_key.get((src, dst, goal))

    def weight(self, edge: TaskEdge, goal: Goal) -> float:
        info = self._by_key.get((edge.src, edge.dst, goal))
        return math.inf if info is None else info.weight

    def pruned_edges(self) -> list[tuple[int, int]]:
        """Plannable edges all of whose goals are pruned."""
        edges = [e for e in self.compiled.task_graph.edges if not e.violation]
        return [(e.src, e.dst) for e in edges if all(math.isinf(self.weight(e, g)) for g in e.goals)]


@dataclass(frozen=True, slots=True)
class WeightRules:
    weight_rule: str = "value"
    value_floor: float = 1e-3
    states_per_node: int = 32
    current_state_first_edge: bool = True
    strengthen_goals: bool = True
    evidence_strength: float = 0.0
    evidence_pooling: bool = False
    relaxation_bound: bool = False
    event_observed: bool = False
    edge_observed: str = "condition"
    """What of an edge goal must have been observed together (`plausibility.edge_goal_failure`)."""
    last_resort: bool = False
    """Where pruning leaves no path from the pursuit's node to acceptance, annotate again keeping
    the goals pruned on no positive evidence, valued as any other (at least value_floor):
    `ExplorerConfig.eval_last_resort`."""


def evidence_posterior(prior: np.ndarray, successes: np.ndarray, attempts: np.ndarray, strength: float) -> np.ndarray:
    """Posterior mean of a success probability with a Beta(s·v, s·(1 − v)) prior (v = `prior`,
    s = `strength` > 0) after `successes` out of `attempts` pursuits: (s·v + successes) / (s + attempts)."""
    return (strength * np.asarray(prior, dtype=np.float64) + successes) / (strength + np.asarray(attempts, dtype=np.float64))


def edge_weight(value: float, utility: float, rules: WeightRules) -> float:
    x = value + utility if rules.weight_rule == "value+utility" else value
    return -math.log(min(max(x, rules.value_floor), 1.0))


class EdgeEvaluator:
    """Values, weights and pruning of task-graph edges from what the agent has learned."""

    def __init__(
        self,
        *,
        layout: GoalLayout,
        memory: StateMemory,
        tracker: GoalTracker,
        values: ValueFn,
        rules: WeightRules,
        gvf_values: GoalValueFn | None = None,
    ) -> None:
        self.layout = layout
        self.memory = memory
        self.tracker = tracker
        self.values = values
        self.gvf_values = gvf_values
        self.rules = rules
        self._codec = LabelCodec(layout.propositions)
        self.verdicts: Mapping[Goal, Verdict] = {}
        self.version = 0
        self._failure: dict[tuple[Goal, bool], str] = {}
        self._node_value: dict[tuple[tuple[Cube, ...], Goal], tuple[float, int, str]] = {}
        self._node_states: dict[tuple[Cube, ...], tuple[np.ndarray, list[frozenset[str]]] | None] = {}

    def refresh(self, verdicts: Mapping[Goal, Verdict]) -> None:
        """New verdicts and/or a changed critic: drop every cached value and judgement."""
        self.verdicts = verdicts
        self.version += 1
        self._failure.clear()
        self._node_value.clear()
        self._node_states.clear()

    # ---- pieces ----------------------------------------------------------------------------------

    def goal_failure(self, goal: Goal, unevidenced_allowed: bool = False) -> str:
        key = (goal, unevidenced_allowed)
        if key not in self._failure:
            self._failure[key] = edge_goal_failure(goal, self.tracker, self.verdicts, self.rules.edge_observed,
                                                   unevidenced_allowed=unevidenced_allowed)  # fmt: skip
        return self._failure[key]

    def utility(self, goal: Goal) -> float:
        """u(g) = R(g) + novel(g) of a tracked goal; an untracked conjunction takes its most useful tracked sub-goal's."""
        u = self.tracker.utility()
        if goal in self.tracker:
            return float(u[self.tracker.index(goal)])
        subs = [float(u[k]) for k, h in enumerate(self.tracker.goals) if sub_goal(h, goal)]
        return max(subs, default=0.0)

    def _value_batch(self, obs: np.ndarray, goals: list[Goal], labels: list[frozenset[str]] | None = None) -> tuple[np.ndarray, list[str]]:
        """(len(goals),) mean value over the rows of `obs` for each goal, and why each goal cannot
        be planned on from any row ('' if it can).

        labels: each row's label; with `strengthen_goals`, each row is valued for the goal the
        low-level policy would pursue from there (`ltlx.explorer.goal_stats.strengthen`), and with
        `evidence_strength` > 0 each row's V_seek is updated with that goal's pursuit record from
        the row's label pattern (rows without labels keep V_seek). With `relaxation_bound`, a
        row's value is at most that of each of its goal's reach literals sought alone. With
        `event_observed`, a row whose goal asks for an event never observed is worth 0, and a goal
        that asks for one from every row is pruned.
        """
        pursued = [[self._pursued(g, lab) for lab in labels] for g in goals] if labels is not None else [[g] * len(obs) for g in goals]
        codes = None if labels is None else pattern_codes(np.stack([self._codec.row(lab) for lab in labels])).tolist()
        values = self._believed_values(obs, pursued, codes)
        if self.rules.relaxation_bound:
            values = np.minimum(values, self._relaxation_values(obs, pursued, codes))
        why = [""] * len(goals)
        if self.rules.event_observed and labels is not None:
            unobserved = self._unobserved_events(pursued, labels)
            values = np.where(unobserved, 0.0, values)
            why = ["asks for an event never observed" if row.all() else "" for row in unobserved]
        return values.mean(axis=1), why

    def _unobserved_events(self, pursued: list[list[Goal]], labels: list[frozenset[str]]) -> np.ndarray:
        """bool (len(pursued), len(labels)): pursued[i][j] has a reach literal, false in labels[j],
        that no observed transition has brought about (a door seen unlocked and never locked
        again: reach(!door_unlocked) from where it is unlocked). §3.2's Observed criterion asks
        that a goal's condition was seen; a reach goal from a state outside it asks for an event."""
        seen: dict[tuple[str, bool], bool] = {}
        out = np.zeros((len(pursued), len(labels)), dtype=bool)
        for i, row in enumerate(pursued):
            for j, (goal, label) in enumerate(zip(row, labels, strict=True)):
                for literal in goal.reach:
                    if (literal[0] in label) != literal[1]:
                        if literal not in seen:
                            seen[literal] = self.tracker.event_observed(literal)
                        if not seen[literal]:
                            out[i, j] = True
                            break
        return out

    def _believed_values(self, obs: np.ndarray, pursued: list[list[Goal]], codes: list[int] | None) -> np.ndarray:
        """(len(pursued), len(obs)): V_seek of row j for pursued[i][j], updated with its pursuit
        record from row j's label pattern `codes[j]` when `evidence_strength` > 0 (None: V_seek)."""
        values = self._row_values(obs, pursued)
        if self.rules.evidence_strength > 0 and codes is not None:
            strength = self.rules.evidence_strength
            if self.rules.evidence_pooling:
                pooled = np.array([[self.tracker.pooled_evidence_of(p) for p in row] for row in pursued])
                values = evidence_posterior(values, pooled[..., 0], pooled[..., 1], strength)
            record = np.array([[self.tracker.evidence_of(p, c) for p, c in zip(row, codes, strict=True)] for row in pursued])
            values = evidence_posterior(values, record[..., 0], record[..., 1], strength)
        return values

    def _relaxation_values(self, obs: np.ndarray, pursued: list[list[Goal]], codes: list[int] | None) -> np.ndarray:
        """(len(pursued), len(obs)): the least value, at row j, of reach(r) alone over the reach
        literals r of pursued[i][j] (1 where it has no other literal to drop).

        Whatever brings about every reach literal while keeping the maintain ones also brings about
        each reach literal alone, so P(reach R, maintain M) <= min over r in R of P(reach r). The
        bound is read from the goals that hindsight relabelling trains most (one reach literal, no
        constraint); it holds the V_seek of a conjunction or a constrained variant, each pursued
        too rarely for its own record to count, to what its parts have shown.
        """
        def parts(goal: Goal) -> list[Goal]:
            if not goal.reach or (len(goal.reach) == 1 and not goal.maintain):
                return []
            return [Goal.trusted((literal,), ()) for literal in goal.reach]

        relaxed = [[parts(p) for p in row] for row in pursued]
        singles = sorted({s for row in relaxed for ps in row for s in ps}, key=lambda g: g.reach)
        bound = np.ones((len(pursued), len(obs)))
        if not singles:
            return bound
        single_values = self._believed_values(obs, [[s] * len(obs) for s in singles], codes)
        index = {s: k for k, s in enumerate(singles)}
        for i, row in enumerate(relaxed):
            for j, ps in enumerate(row):
                if ps:
                    bound[i, j] = min(single_values[index[s], j] for s in ps)
        return bound

    def _pursued(self, goal: Goal, label: frozenset[str]) -> Goal:
        return strengthen(goal, label, self.layout.space) if self.rules.strengthen_goals else goal

    def _row_values(self, obs: np.ndarray, pursued: list[list[Goal]]) -> np.ndarray:
        """(len(pursued), len(obs)) V_seek of row j for pursued[i][j]."""
        n = len(obs)
        out = np.zeros((len(pursued), n))
        critic: list[tuple[int, int]] = []  # (goal, row) pairs without a GVF
        for i, rows in enumerate(pursued):
            if self.gvf_values is None:
                critic.extend((i, j) for j in range(n))
            elif rows and all(p == rows[0] for p in rows):  # one goal for every row: one GVF call
                v = self.gvf_values(obs, rows[0])
                if v is None:
                    critic.extend((i, j) for j in range(n))
                else:
                    out[i] = v
            else:
                for j, p in enumerate(rows):
                    v = self.gvf_values(obs[j : j + 1], p)
                    if v is None:
                        critic.append((i, j))
                    else:
                        out[i, j] = v[0]
        if critic:
            gi, rj = np.array(critic).T
            out[gi, rj] = self.values(obs[rj], self.layout.encode_many(pursued[i][j] for i, j in critic))
        return out

    def _states(self, node: TaskNode) -> tuple[np.ndarray, list[frozenset[str]]] | None:
        if node.label_cubes not in self._node_states:
            self._node_states[node.label_cubes] = self.memory.labelled_states_for(node.label_cubes, self.rules.states_per_node)
        return self._node_states[node.label_cubes]

    def _node_values(self, node: TaskNode, goals: list[Goal]) -> dict[Goal, tuple[float, int, str]]:
        missing = [g for g in goals if (node.label_cubes, g) not in self._node_value]
        if missing:
            found = self._states(node)
            if found is None:
                for g in missing:
                    self._node_value[(node.label_cubes, g)] = (self.rules.value_floor, 0, "")
            else:
                states, labels = found
                means, why = self._value_batch(states, missing, labels)
                for g, v, w in zip(missing, means, why, strict=True):
                    self._node_value[(node.label_cubes, g)] = (float(v), len(states), w)
        return {g: self._node_value[(node.label_cubes, g)] for g in goals}

    # ---- the whole graph -------------------------------------------------------------------------

    def annotate(
        self, compiled: CompiledFormula, current: tuple[int, np.ndarray] | None = None, current_label: frozenset[str] | None = None
    ) -> Annotation:
        """Value, weigh and prune every edge goal; `current` = (node, obs) values edges out of the
        agent's current node at its current state (if current_state_first_edge), whose label is
        `current_label`. With `rules.last_resort`, where pruning leaves no path from the current
        node (the initial one without `current`) to acceptance, the goals pruned on no positive
        evidence are valued and kept."""
        strict = self._annotate(compiled, current, current_label, unevidenced_allowed=False)
        if not self.rules.last_resort:
            return strict
        # the strict annotation's plan starts at the initial node: plan again only from elsewhere
        plan = strict.plan if current is None else shortest_path(compiled.task_graph, current[0], strict.weight)
        if plan is not None:
            return strict
        return self._annotate(compiled, current, current_label, unevidenced_allowed=True)

    def _annotate(
        self, compiled: CompiledFormula, current: tuple[int, np.ndarray] | None, current_label: frozenset[str] | None,
        *, unevidenced_allowed: bool,
    ) -> Annotation:  # fmt: skip
        graph = compiled.task_graph
        plannable = [e for e in graph.edges if not e.violation]
        by_src: dict[int, list[Goal]] = {}
        for e in plannable:
            for g in e.goals:
                if not self.goal_failure(g, unevidenced_allowed):
                    by_src.setdefault(e.src, [])
                    if g not in by_src[e.src]:
                        by_src[e.src].append(g)
        values: dict[tuple[int, Goal], tuple[float, int, str]] = {}
        for src, goals in by_src.items():
            if current is not None and self.rules.current_state_first_edge and src == current[0]:
                obs = np.asarray(current[1])[None]
                labels = None if current_label is None else [current_label]
                means, why = self._value_batch(obs, goals, labels)
                for g, v, w in zip(goals, means, why, strict=True):
                    values[(src, g)] = (float(v), 1, w)
            else:
                for g, vn in self._node_values(graph.node(src), goals).items():
                    values[(src, g)] = vn
        infos = []
        for e in plannable:
            for g in e.goals:
                why = self.goal_failure(g, unevidenced_allowed)
                if why:
                    infos.append(EdgeGoalInfo(e.src, e.dst, g, math.nan, math.inf, why, 0))
                    continue
                v, n, pruned = values[(e.src, g)]
                if pruned:
                    infos.append(EdgeGoalInfo(e.src, e.dst, g, math.nan, math.inf, pruned, n))
                    continue
                u = self.utility(g) if self.rules.weight_rule == "value+utility" else 0.0
                infos.append(EdgeGoalInfo(e.src, e.dst, g, v, edge_weight(v, u, self.rules), "", n))
        usable = {(i.src, i.dst) for i in infos if not math.isinf(i.weight)}
        seen, stack = {graph.initial}, [graph.initial]
        while stack:
            n = stack.pop()
            for src, dst in usable:
                if src == n and dst not in seen:
                    seen.add(dst)
                    stack.append(dst)
        partial = Annotation(compiled, tuple(infos), frozenset(seen), None)
        plan = shortest_path(graph, graph.initial, partial.weight)
        return Annotation(compiled, tuple(infos), frozenset(seen), plan)

    def weigher(
        self, compiled: CompiledFormula, state_of: Callable[[], tuple[int, np.ndarray, frozenset[str], int]]
    ) -> Callable[[TaskEdge, Goal], float]:
        """An EdgeWeight for `Pursuit` that annotates lazily, only when the pursuit (re)plans.

        state_of() -> (the pursuit's node, the agent's current observation and label, a tick that
        changes whenever they do); one annotation serves every edge of one planning call.
        """
        last: list[Any] = [None, None]

        def weigh(edge: TaskEdge, goal: Goal) -> float:
            node, obs, label, tick = state_of()
            key = (node, tick, self.version)
            if last[0] != key:
                last[0], last[1] = key, self.annotate(compiled, (node, obs), label)
            return last[1].weight(edge, goal)

        return weigh
