"""Algorithm 3: the novelty budget, l_max, only formulas with a path; the queue's pick-best-of-5 rule."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules
from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.hypotheses import HypothesisQueue, HypothesisSampler, choose_template, draw_goals, pick_best
from ltlx.explorer.plausibility import PlausibilityRules, judge
from ltlx.ltl.templates import TEMPLATES
from ltlx.taskgraph.goals import GoalLayout, GoalSpace

pytestmark = pytest.mark.spot
LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)


def test_draws_stop_at_the_novelty_budget_or_l_max() -> None:
    rng = np.random.default_rng(0)
    p = np.full(6, 1 / 6)
    assert len(draw_goals(p, np.full(6, 0.5), novel_max=0.9, l_max=5, rng=rng)) == 2  # 0.5 < 0.9, 1.0 >= 0.9
    assert len(draw_goals(p, np.full(6, 0.01), novel_max=0.9, l_max=3, rng=rng)) == 3  # budget never spent
    assert len(draw_goals(p, np.full(6, 2.0), novel_max=0.9, l_max=3, rng=rng)) == 1  # always at least one
    drawn = draw_goals(np.array([0.0, 0.0, 1.0]), np.zeros(3), novel_max=1.0, l_max=3, rng=rng)
    assert drawn == [2]  # zero-probability goals are never drawn; no repeats
    for _ in range(50):
        d = draw_goals(p, np.full(6, 0.1), novel_max=0.35, l_max=10, rng=rng)
        assert len(d) == len(set(d)) == 4


def test_template_arity() -> None:
    rng = np.random.default_rng(0)
    ts = [TEMPLATES[n] for n in ("sequence-1", "sequence-2", "chained-until-2")]
    assert choose_template(ts, 2, rng).arity == 2  # type: ignore[union-attr]
    assert choose_template(ts, 4, rng).arity == 2  # type: ignore[union-attr]
    assert choose_template([TEMPLATES["sequence-3"]], 2, rng) is None


def _setup(rows: str) -> tuple[GoalTracker, EdgeEvaluator]:
    tracker = GoalTracker(LAYOUT)
    lab = np.array([[p in r for p in "abc"] for r in rows.split(",")], dtype=bool)
    tracker.observe(lab, None)
    memory = StateMemory(LAYOUT.propositions, 4)
    memory.add(np.zeros((len(lab), 1), dtype=np.float32), lab, np.random.default_rng(0))
    ev = EdgeEvaluator(layout=LAYOUT, memory=memory, tracker=tracker, values=lambda o, g: np.full(len(o), 0.5), rules=WeightRules())
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    return tracker, ev


def test_sampler_honours_the_budget_and_returns_only_formulas_with_a_path() -> None:
    tracker, ev = _setup(",a,b,c")
    sampler = HypothesisSampler(layout=LAYOUT, templates=("sequence-1", "sequence-2", "sequence-3", "chained-until-2"),
                                novel_max=10.0, l_max=2, max_resamples=20)  # fmt: skip
    rng = np.random.default_rng(0)
    for k in range(30):
        h, ann = sampler.sample(tracker, ev.verdicts, ev, rng, step=5, hyp_id=k)
        assert h is not None and ann is not None and ann.plan is not None
        assert len(h.goals) == 2 == TEMPLATES[h.template].arity  # the budget is never spent: l_max goals
        assert h.compiled.task_graph.goal_reachable()
        assert all(g.reach for g in h.goals)  # reach(!a) etc. would be candidates too, but ...
    # a & b never held together: a formula needing it can never be returned
    sampler1 = HypothesisSampler(layout=LAYOUT, templates=("sequence-1",), novel_max=0.5, l_max=1, max_resamples=50)
    for k in range(20):
        h, _ = sampler1.sample(tracker, ev.verdicts, ev, rng, step=0, hyp_id=k)
        assert h is not None and h.template == "sequence-1" and len(h.goals) == 1


def test_sampler_gives_up_when_no_path_survives() -> None:
    tracker, ev = _setup(",")  # nothing but the empty label: a, b, c unobserved
    sampler = HypothesisSampler(layout=LAYOUT, templates=("sequence-1",), novel_max=1.0, l_max=1, max_resamples=5)
    h, ann = sampler.sample(tracker, ev.verdicts, ev, np.random.default_rng(0), step=0, hyp_id=0)
    # Only reach(!p) goals are observed; F(!p) is satisfied at once from every observed state, so any
    # returned hypothesis still has a path; unobserved positive goals never appear.
    assert h is None or all(not v for g in h.goals for _, v in g.reach)
    fb = sampler.fallback(np.array([True, False, True]), np.random.default_rng(0), step=0, hyp_id=1)
    assert fb.fallback and fb.formula == "F(b)" and fb.compiled.task_graph.goal_reachable()


def test_pick_best_of_five_takes_the_highest_first_edge_value() -> None:
    tracker, ev = _setup(",a,b,c")
    sampler = HypothesisSampler(layout=LAYOUT, templates=("sequence-1",), novel_max=1.0, l_max=1, max_resamples=5)
    queue = HypothesisQueue()
    rng = np.random.default_rng(3)
    for k in range(7):
        h, _ = sampler.sample(tracker, ev.verdicts, ev, rng, step=0, hyp_id=k)
        assert h is not None
        queue.push(h)
    five = queue.take(5)
    assert [h.id for h in five] == [0, 1, 2, 3, 4] and len(queue) == 2
    values = {0: 0.2, 1: None, 2: 0.9, 3: 0.9, 4: 0.1}
    assert pick_best(five, lambda h: values[h.id]) == 2  # highest value; ties go to the earlier one
    assert pick_best(five, lambda h: None) is None
