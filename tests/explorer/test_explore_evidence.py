"""Edge values that believe the pursuit record, and hypotheses built from recorded preconditions."""

from __future__ import annotations

import io

import numpy as np
import pytest
import torch

from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.edge_values import EdgeEvaluator, StateMemory, WeightRules, evidence_posterior
from ltlx.explorer.goal_stats import GoalTracker
from ltlx.explorer.hypotheses import HypothesisSampler, draw_preconditions
from ltlx.explorer.plausibility import GvfSummary, PlausibilityRules, judge
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

LAYOUT = GoalLayout(("a", "b", "c"), GoalSpace.FULL)
REACH_A, REACH_B, REACH_C = (Goal.of(reach={p: True}) for p in "abc")


def _labels(rows: str) -> np.ndarray:
    """'a,ab,' -> bool (3, 3): one label per comma-separated field."""
    return np.array([[p in r for p in "abc"] for r in rows.split(",")], dtype=bool)


def _evaluator(tracker: GoalTracker, rows: str, strength: float, pooling: bool = False) -> EdgeEvaluator:
    tracker.observe(_labels(rows), None)
    memory = StateMemory(LAYOUT.propositions, 4)
    memory.add(np.zeros((len(rows.split(",")), 1), dtype=np.float32), _labels(rows), np.random.default_rng(0))
    ev = EdgeEvaluator(
        layout=LAYOUT, memory=memory, tracker=tracker, values=lambda o, g: np.full(len(o), 0.9),
        rules=WeightRules(evidence_strength=strength, evidence_pooling=pooling),
    )  # fmt: skip
    ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
    return ev


def test_posterior_is_the_prior_without_pursuits_and_follows_the_record() -> None:
    prior = np.array([0.9, 0.9, 0.2])
    post = evidence_posterior(prior, np.array([0.0, 0.0, 30.0]), np.array([0.0, 30.0, 30.0]), strength=10.0)
    assert post[0] == pytest.approx(0.9)
    assert post[1] == pytest.approx(9.0 / 40.0)  # 30 failures outweigh a prior worth 10 pursuits
    assert post[2] == pytest.approx(32.0 / 40.0)  # 30 successes lift a pessimistic prior


@pytest.mark.spot
def test_edge_value_falls_with_failed_pursuits_and_recovers_with_successes() -> None:
    tracker = GoalTracker(LAYOUT, evidence_memory=20)
    ev = _evaluator(tracker, ",a,b,ab", strength=5.0)
    compiled = compile_formula("F(b)", LAYOUT.space, propositions=LAYOUT.propositions)
    obs = np.zeros(1, dtype=np.float32)

    def value(label: str) -> float:
        ann = ev.annotate(compiled, (0, obs), frozenset(label))
        (info,) = [i for i in ann.goals if i.goal == REACH_B]
        return info.value

    assert value("") == pytest.approx(0.9)  # no pursuits yet: V_seek alone
    failed, reached = _labels("c,,c"), _labels(",c,b")
    for _ in range(40):
        tracker.record_pursuit(REACH_B, failed, 0.0, start=_labels("")[0])
    low = value("")
    assert low < 0.25
    assert value("a") == pytest.approx(0.9)  # pursuits begun in another label pattern are another record
    weights = [i.weight for i in ev.annotate(compiled, (0, obs), frozenset()).goals if i.goal == REACH_B]
    assert weights[0] == pytest.approx(-np.log(low))  # lower value, higher weight
    for _ in range(40):
        tracker.record_pursuit(REACH_B, reached, 0.0, start=_labels("")[0])
    assert value("") > 0.8  # forgetting: the recent successes dominate the old failures
    with pytest.raises(ValueError, match="start"):
        tracker.record_pursuit(REACH_B, failed, 0.0)  # the record is keyed by the start label


@pytest.mark.spot
def test_pooled_records_carry_failures_from_other_start_patterns() -> None:
    compiled = compile_formula("F(b)", LAYOUT.space, propositions=LAYOUT.propositions)
    obs = np.zeros(1, dtype=np.float32)
    values = {}
    for pooling in (False, True):
        tracker = GoalTracker(LAYOUT, evidence_memory=100)
        ev = _evaluator(tracker, ",a,b,ab", strength=5.0, pooling=pooling)
        for _ in range(40):  # failures from the empty pattern only
            tracker.record_pursuit(REACH_B, _labels("c,,c"), 0.0, start=_labels("")[0])
        ev.refresh(judge(tracker, None, PlausibilityRules(0.1, 0.05)))
        attempts = tracker.pooled_evidence_of(REACH_B)[1]
        values[pooling] = {
            label: [i for i in ev.annotate(compiled, (0, obs), frozenset(label)).goals if i.goal == REACH_B][0].value
            for label in ("", "a")
        }
    assert values[False]["a"] == pytest.approx(0.9)  # another pattern's record alone: V_seek
    assert attempts == pytest.approx((1 - 0.99**40) / 0.01)  # 40 forgetting counts
    assert values[True]["a"] == pytest.approx(5 * 0.9 / (5 + attempts))  # the pooled record is its prior
    # where the pattern has its own record, pooling counts those pursuits twice over the prior
    assert values[True][""] < values[False][""] < 0.25
    pooled = GoalTracker(LAYOUT, evidence_memory=100)
    pooled.record_pursuit(REACH_B, _labels("b"), 0.0, start=_labels("")[0])
    pooled.record_pursuit(REACH_B, _labels("c"), 0.0, start=_labels("a")[0])
    assert pooled.pooled_evidence_of(REACH_B) == pytest.approx((0.99, 1.99))  # forgetting as per pattern


def test_records_are_kept_only_when_enabled() -> None:
    tracker = GoalTracker(LAYOUT)
    tracker.record_pursuit(REACH_B, _labels("c,c"), 0.0)  # no start label needed
    assert tracker.evidence == {} and tracker.onsets.sum() == 0


def _precondition_tracker() -> GoalTracker:
    """b is reached only right after a held; a otherwise holds in few of the visited states."""
    tracker = GoalTracker(LAYOUT, precondition_window=3)
    tracker.observe(_labels(",,,,,,c,c,,,a,b"), None)
    for _ in range(4):
        trajectory = _labels("c,,a,a,ab")
        tracker.observe(trajectory[1:], trajectory[:-1])
        tracker.record_pursuit(REACH_B, trajectory[1:], 0.0, start=trajectory[0])
    return tracker


def test_preconditions_are_what_held_shortly_before_the_achievement() -> None:
    tracker = _precondition_tracker()
    lifts = tracker.precondition_lifts()
    b, a, c = tracker.index(REACH_B), tracker.index(REACH_A), tracker.index(REACH_C)
    assert tracker.onsets[b] == 4
    # the window before b's onset is (, a, a): a held in 2 of its 3 states
    support_a = tracker.before[b, a] / tracker.onsets[b]
    assert support_a == pytest.approx(2 / 3)
    assert lifts[b, a] == pytest.approx(2 / 3 - tracker.fraction_holding()[a])
    assert lifts[b, a] == lifts[b].max() > 0
    assert lifts[b, c] == 0.0  # c held before the window only
    assert lifts[b, tracker.index(Goal.of(reach={"b": False}))] == 0.0  # contradicts b: trivially before
    assert lifts[b, b] == 0.0
    assert lifts[c].sum() == 0.0  # c's onsets in a segment's first state have no recorded past


def test_precondition_chains_end_with_the_target_and_respect_l_max() -> None:
    lifts = np.zeros((3, 3))
    lifts[2, 1] = 1.0  # 1 precedes 2, 0 precedes 1
    lifts[1, 0] = 1.0
    rng = np.random.default_rng(0)
    utility, novelty = np.ones(3), np.zeros(3)
    for _ in range(20):
        chain = draw_preconditions(lifts, utility, novelty, novel_max=1.0, l_max=3, rng=rng)
        assert chain in ([0, 1, 2], [0, 1])
    assert draw_preconditions(lifts, utility, novelty, novel_max=1.0, l_max=2, rng=rng) in ([1, 2], [0, 1])
    # the preconditions' novelty budget: after one precondition worth 1.0 the chain stops
    assert len(draw_preconditions(lifts, np.array([0, 0, 1.0]), np.ones(3), 1.0, 3, rng) or []) == 2
    assert draw_preconditions(np.zeros((3, 3)), utility, novelty, 1.0, 3, rng) is None


@pytest.mark.spot
@pytest.mark.parametrize("rate", [0.0, 0.3, 1.0])
def test_sampler_proposes_precondition_sequences_at_the_configured_rate(rate: float) -> None:
    tracker = _precondition_tracker()
    ev = _evaluator(tracker, ",a,b,ab,c", strength=0.0)
    sampler = HypothesisSampler(
        layout=LAYOUT, templates=("sequence-1", "sequence-2"), novel_max=10.0, l_max=2, max_resamples=20, precondition_rate=rate,
    )  # fmt: skip
    rng = np.random.default_rng(1)
    hyps = [sampler.sample(tracker, ev.verdicts, ev, rng, step=0, hyp_id=k)[0] for k in range(300)]
    assert all(h is not None for h in hyps)
    pre = [h for h in hyps if h is not None and h.from_preconditions]
    assert len(pre) / len(hyps) == pytest.approx(rate, abs=0.06)
    lifts = tracker.precondition_lifts()
    for h in pre:
        first, target = (tracker.index(g) for g in h.goals)
        assert lifts[target, first] > 0  # the earlier goal held shortly before the later one
        assert h.template == "sequence-2+preconditions"
    if rate > 0:
        assert any(h.formula == "F(a & F(b))" for h in pre)


@pytest.mark.spot
def test_a_goal_the_fit_could_not_judge_is_proposed_only_after_its_preconditions() -> None:
    tracker = _precondition_tracker()
    ev = _evaluator(tracker, ",a,b,ab,c", strength=0.0)
    goals = list(tracker.goals)
    fit = GvfSummary.from_values(
        1, goals, np.full((2, len(goals)), 0.9), np.zeros((2, len(goals))), positives=[0 if g == REACH_B else 50 for g in goals]
    )
    verdicts = judge(tracker, fit, PlausibilityRules(0.1, 0.05, min_positives=1))
    assert verdicts[REACH_B].unsampled and verdicts[REACH_B].plausible and not verdicts[REACH_A].unsampled
    ev.refresh(verdicts)
    sampler = HypothesisSampler(
        layout=LAYOUT, templates=("sequence-1", "sequence-2"), novel_max=10.0, l_max=2, max_resamples=20, precondition_rate=0.3,
    )  # fmt: skip
    rng = np.random.default_rng(1)
    hyps = [h for h in (sampler.sample(tracker, verdicts, ev, rng, step=0, hyp_id=k)[0] for k in range(300)) if h is not None]
    ordinary = [h for h in hyps if not h.from_preconditions]
    chains = [h for h in hyps if h.from_preconditions]
    assert len(ordinary) > 150 and all(REACH_B not in h.goals for h in ordinary)
    assert any(h.goals[-1] == REACH_B for h in chains)
    assert all(REACH_B not in h.goals[:-1] for h in chains)  # never another goal's precondition
    # judged by the fit (min_positives 0), b's GVF reads 0.9 as the others': ordinary draws take it too
    plain = judge(tracker, fit, PlausibilityRules(0.1, 0.05))
    ev.refresh(plain)
    assert any(REACH_B in h.goals for h in (sampler.sample(tracker, plain, ev, rng, step=0, hyp_id=k)[0] for k in range(100)) if h and not h.from_preconditions)


def test_records_survive_a_state_dict_round_trip() -> None:
    tracker = _precondition_tracker()
    tracker.evidence_memory = 10
    tracker.record_pursuit(REACH_B, _labels("c,b"), 0.0, start=_labels("a")[0])
    tracker.record_pursuit(Goal.of(reach={"b": True}, maintain={"a": True}), _labels("a"), 0.0, start=_labels("a")[0])
    buf = io.BytesIO()
    torch.save(tracker.state_dict(), buf)
    buf.seek(0)
    restored = GoalTracker(LAYOUT, precondition_window=3, evidence_memory=10)
    restored.load_state_dict(torch.load(buf, weights_only=True))
    assert restored.evidence == tracker.evidence and len(restored.evidence) == 2
    assert restored.pooled_evidence == tracker.pooled_evidence and len(restored.pooled_evidence) == 2
    np.testing.assert_array_equal(restored.onsets, tracker.onsets)
    np.testing.assert_array_equal(restored.before, tracker.before)
    for t in (tracker, restored):  # both go on identically
        t.record_pursuit(REACH_B, _labels("a,ab"), 0.0, start=_labels("")[0])
    assert restored.evidence == tracker.evidence and restored.pooled_evidence == tracker.pooled_evidence
    # a checkpoint written before the pooled record rebuilds it from the per-pattern records
    state = tracker.state_dict()
    del state["pooled_goals"], state["pooled_values"]
    older = GoalTracker(LAYOUT, precondition_window=3, evidence_memory=10)
    older.load_state_dict(state)
    s_b, a_b = (sum(v[k] for (g, _), v in tracker.evidence.items() if g == REACH_B) for k in (0, 1))
    assert older.pooled_evidence_of(REACH_B) == pytest.approx((s_b, a_b))
    np.testing.assert_array_equal(restored.precondition_lifts(), tracker.precondition_lifts())


def test_records_grow_with_recombined_goals() -> None:
    tracker = _precondition_tracker()
    size = len(tracker)
    assert tracker.add(Goal.of(reach={"a": True, "b": True}))
    assert tracker.before.shape == (size + 1, size + 1) and tracker.onsets.shape == (size + 1,)


@pytest.mark.parametrize(
    "field, value", [("evidence_strength", -1.0), ("precondition_rate", 1.5), ("evidence_memory", 0), ("precondition_window", 0)]
)
def test_config_rejects_bad_values(field: str, value: float) -> None:
    with pytest.raises(ValueError):
        ExplorerConfig(**{field: value})


def test_defaults_keep_both_off() -> None:
    cfg = ExplorerConfig()
    assert cfg.evidence_strength == 0.0 and cfg.precondition_rate == 0.0
