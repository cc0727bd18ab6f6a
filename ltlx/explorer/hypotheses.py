"""Hypothesis sampling (§3.2 "Generating desirable LTL tasks", Appendix B Algorithm 3, B.1 templates).

1. Candidates are the plausible tracked goals with at least one reach literal; p(g) ∝ u(g) =
   R(g) + novel(g) (negative utilities count as 0; all-zero utilities give a uniform draw). A goal
   the last GVF fit could not judge for want of positive examples (`lspi.min_positives`) is left
   out of this draw and may only be a precondition sequence's target (below).
2. Goals are drawn without replacement while Σ_{g ∈ G} novel(g) < novel_max and |G| < l_max
   (Algorithm 3's inner loop, so at least one goal is drawn).
3. A configured template of arity |G| is chosen uniformly and filled with the goals' conditions in
   the order drawn (a conjunction such as `w & !j` for a recombined goal); if no template has that
   arity, the largest smaller arity is used with the first goals drawn.
4. The formula is compiled, its task graph pruned and weighted (`EdgeEvaluator.annotate`); the
   attempt succeeds when a path from the initial node to a goal node survives. Otherwise the whole
   draw is repeated, up to `max_resamples` attempts.

With `precondition_rate` r > 0, each attempt is, with probability r, a *precondition sequence*
instead of steps 1–2: a target drawn ∝ u(g) among the candidates with a recorded precondition
(`GoalTracker.preconditions`), then goals drawn ∝ their lift as a precondition of the goal drawn
last, while |G| < l_max and the preconditions' Σ novel(g) < novel_max; the template (step 3) is
filled earliest first and, if it takes fewer goals, with the last ones (the target kept). So a rare
goal is proposed together with what held shortly before it was achieved:
F(holding_key & F(door_unlocked)). Steps 3–4 are shared.

At run time `pick_best` takes `queue_pick` (5) hypotheses from the queue and pursues the one whose
first planned edge, from the agent's current state, has the highest value v (with
`pick_rule: first-edge-utility`, the highest v · Σ u(g) over its goals).

With novelty from the state (`sample(..., here=label)`, `explorer.novelty: from-state`), step 1
draws ∝ R(g) + novel(g) from that state (`GoalTracker.novelty_at`) among the candidates that do
not hold there, and the `queue_pick` hypotheses are drawn for the state that asks for them.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ltlx.explorer.edge_values import Annotation, EdgeEvaluator
from ltlx.explorer.goal_stats import GoalTracker, goal_text
from ltlx.explorer.plausibility import Verdict
from ltlx.ltl.formula import ap, to_spot
from ltlx.ltl.labels import LabelCodec
from ltlx.ltl.templates import TEMPLATES, Template
from ltlx.taskgraph.compile import CompiledFormula, compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout

PRECONDITION_SUFFIX = "+preconditions"
"""Appended to a precondition sequence's template name, so hypothesis logs tell the two draws apart."""


@dataclass(frozen=True, slots=True)
class Hypothesis:
    id: int
    formula: str
    template: str
    """The template's name; PRECONDITION_SUFFIX appended when the goals are a precondition sequence."""
    goals: tuple[Goal, ...]
    compiled: CompiledFormula
    step: int
    """Env step at which it was sampled."""
    attempts: int
    """Draws it took (1 = the first draw had a path)."""
    pruned_edges: int
    fallback: bool = False
    """F(p) for a proposition p false now, drawn uniformly: used when sampling found nothing."""

    @property
    def from_preconditions(self) -> bool:
        """Its goals are a precondition sequence (the template name carries PRECONDITION_SUFFIX)."""
        return self.template.endswith(PRECONDITION_SUFFIX)

    @property
    def nodes(self) -> int:
        return len(self.compiled.task_graph.nodes)

    @property
    def edges(self) -> int:
        return len(self.compiled.task_graph.edges)


def sampling_probabilities(utility: np.ndarray) -> np.ndarray:
    """p(g) = u(g) / Σ u(g′) over the given goals, with u clipped at 0 (uniform if all are 0)."""
    u = np.clip(np.asarray(utility, dtype=np.float64), 0.0, None)
    total = u.sum()
    return u / total if total > 0 else np.full(len(u), 1.0 / max(len(u), 1))


def draw_goals(probabilities: np.ndarray, novelty: np.ndarray, novel_max: float, l_max: int, rng: np.random.Generator) -> list[int]:
    """Algorithm 3's inner loop: indices drawn ∝ p without replacement until the budget is spent."""
    p = np.asarray(probabilities, dtype=np.float64).copy()
    chosen: list[int] = []
    while len(chosen) < l_max and float(np.sum(novelty[chosen])) < novel_max and p.sum() > 0:
        k = int(rng.choice(len(p), p=p / p.sum()))
        chosen.append(k)
        p[k] = 0.0
    return chosen


def draw_preconditions(
    lifts: np.ndarray, utility: np.ndarray, novelty: np.ndarray, novel_max: float, l_max: int, rng: np.random.Generator
) -> list[int] | None:
    """A precondition sequence of candidate indices, earliest first and the target last; None when
    no candidate has a precondition among the candidates.

    lifts: (C, C), [g, h] = candidate h's lift as a precondition of candidate g
    (`GoalTracker.precondition_lifts` restricted to the candidates); utility, novelty: (C,)."""
    has = lifts.sum(axis=1) > 0
    if not has.any():
        return None
    p = sampling_probabilities(np.where(has, utility, 0.0)) * has
    chain = [int(rng.choice(len(p), p=p / p.sum()))]
    while len(chain) < l_max and float(np.sum(novelty[chain[1:]])) < novel_max:
        lift = lifts[chain[-1]].copy()
        lift[chain] = 0.0
        if lift.sum() <= 0:
            break
        chain.append(int(rng.choice(len(lift), p=lift / lift.sum())))
    return chain[::-1]


def choose_template(templates: Sequence[Template], num_goals: int, rng: np.random.Generator) -> Template | None:
    """A template of arity num_goals (uniformly), else of the largest smaller arity, else None."""
    arities = sorted({t.arity for t in templates if t.arity <= num_goals})
    if not arities:
        return None
    options = [t for t in templates if t.arity == arities[-1]]
    return options[int(rng.integers(len(options)))]


class HypothesisSampler:
    def __init__(
        self,
        *,
        layout: GoalLayout,
        templates: Sequence[str],
        novel_max: float,
        l_max: int,
        max_resamples: int,
        use_cache: bool = True,
        precondition_rate: float = 0.0,
        exclusive: tuple[tuple[str, ...], ...] = (),
    ) -> None:
        self.layout = layout
        self.exclusive = exclusive
        self.templates = [TEMPLATES[t] for t in templates]
        self.novel_max = novel_max
        self.l_max = l_max
        self.max_resamples = max_resamples
        self.use_cache = use_cache
        self.precondition_rate = precondition_rate
        self.attempts_total = 0
        self.compile_failures = 0

    def compile(self, text: str) -> CompiledFormula:
        return compile_formula(
            text, self.layout.space, propositions=self.layout.propositions, use_cache=self.use_cache, exclusive=self.exclusive
        )

    def candidates(self, tracker: GoalTracker, verdicts: dict[Goal, Verdict], here: np.ndarray | None = None) -> list[int]:
        """Indices of the plausible, observed tracked goals with a reach literal; with `here` (a
        bool label (P,)), only those whose condition does not hold there."""
        holds = tracker.achieved(here) if here is not None else np.zeros(len(tracker), dtype=bool)
        return [
            k for k, g in enumerate(tracker.goals)
            if g.reach and (g not in verdicts or verdicts[g].plausible) and tracker.counts[k] > 0 and not holds[k]
        ]  # fmt: skip

    def sample(
        self, tracker: GoalTracker, verdicts: dict[Goal, Verdict], evaluator: EdgeEvaluator, rng: np.random.Generator, *, step: int, hyp_id: int,
        here: np.ndarray | None = None,
    ) -> tuple[Hypothesis | None, Annotation | None]:  # fmt: skip
        """One hypothesis with a path from the initial node to a goal node, or (None, None).
        here: the label (P,) of the state it is drawn for, whose novelty it is drawn by
        (`GoalTracker.novelty_at`); None: the global novelty 1 / N(g)."""
        cands = self.candidates(tracker, verdicts, here)
        if not cands:
            return None, None
        novelty = (tracker.novelty() if here is None else tracker.novelty_at(here))[cands]
        utility = tracker.mean_reward()[cands] + novelty
        # a goal too rare for the last fit to judge is hopeless from most states: it is proposed only
        # at the end of a precondition sequence, after what held before it was achieved
        judged = np.array([g not in verdicts or not verdicts[g].unsampled for g in (tracker.goals[k] for k in cands)], dtype=bool)
        probs = sampling_probabilities(utility) * judged
        lifts = tracker.precondition_lifts()[np.ix_(cands, cands)] * judged[None, :] if self.precondition_rate > 0 else None
        for attempt in range(1, self.max_resamples + 1):
            self.attempts_total += 1
            chain = None
            if lifts is not None and rng.random() < self.precondition_rate:
                chain = draw_preconditions(lifts, utility, novelty, self.novel_max, self.l_max, rng)
            drawn = chain if chain is not None else draw_goals(probs, novelty, self.novel_max, self.l_max, rng)
            template = choose_template(self.templates, len(drawn), rng)
            if template is None:
                continue
            # an ordinary draw keeps its first goals, a precondition sequence its last (the target)
            kept = drawn[len(drawn) - template.arity :] if chain is not None else drawn[: template.arity]
            goals = tuple(tracker.goals[cands[k]] for k in kept)
            text = template.fill([goal_text(g) for g in goals])
            try:
                compiled = self.compile(text)
            except ValueError:
                self.compile_failures += 1
                continue
            ann = evaluator.annotate(compiled)
            if ann.plan is None:
                continue
            name = template.name + (PRECONDITION_SUFFIX if chain is not None else "")
            hyp = Hypothesis(
                id=hyp_id, formula=text, template=name, goals=goals, compiled=compiled, step=step,
                attempts=attempt, pruned_edges=len(ann.pruned_edges()),
            )  # fmt: skip
            return hyp, ann
        return None, None

    def fallback(self, label: np.ndarray, rng: np.random.Generator, *, step: int, hyp_id: int) -> Hypothesis:
        """F(p) for a proposition p false in `label` (bool (P,)), drawn uniformly (any p if all hold)."""
        props = self.layout.propositions
        true = LabelCodec(props).names(label)
        free = [p for p in props if p not in true] or list(props)
        p = free[int(rng.integers(len(free)))]
        text = TEMPLATES["sequence-1"].fill([to_spot(ap(p))])
        compiled = self.compile(text)
        return Hypothesis(
            id=hyp_id, formula=text, template="sequence-1", goals=(Goal.of(reach={p: True}),), compiled=compiled,
            step=step, attempts=0, pruned_edges=0, fallback=True,
        )  # fmt: skip


class HypothesisQueue:
    """FIFO of sampled hypotheses waiting to be pursued."""

    def __init__(self) -> None:
        self.items: deque[Hypothesis] = deque()

    def __len__(self) -> int:
        return len(self.items)

    def push(self, hyp: Hypothesis) -> None:
        self.items.append(hyp)

    def take(self, k: int) -> list[Hypothesis]:
        return [self.items.popleft() for _ in range(min(k, len(self.items)))]


def pick_best(candidates: Sequence[Hypothesis], first_edge_value: Callable[[Hypothesis], float | None]) -> int | None:
    """Index of the candidate whose first planned edge has the highest value (None if none has a plan);
    ties go to the earliest in the queue."""
    best, best_value = None, -np.inf
    for i, h in enumerate(candidates):
        v = first_edge_value(h)
        if v is not None and v > best_value:
            best, best_value = i, v
    return best
