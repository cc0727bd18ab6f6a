"""Pursuing infinite-horizon tasks on hand-made label sequences: lassos round and round, stays,
ε-jumps, falling back when a jump was premature, replanning on deviation, rejecting sinks."""

from __future__ import annotations

import math

import pytest

from ltlx.explorer.pursuit import Event, Pursuit
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal

pytestmark = pytest.mark.spot


def one_zone(edge, goal: Goal) -> float:  # noqa: ANN001
    """Weights of a world where at most one proposition holds (ZoneEnv): goals needing two are out."""
    positive = sum(v for _, v in goal.reach) + sum(v for _, v in goal.maintain)
    return math.inf if positive > 1 else 1.0


class LabelAware:
    """`one_zone`, but a goal the current label satisfies already (from the current node) is free:
    what a value map or the ZoneEnv oracle sees when an accepting node is left at once."""

    def __init__(self, pursuit: Pursuit) -> None:
        self.pursuit, self.label = pursuit, frozenset()

    def __call__(self, edge, goal: Goal) -> float:  # noqa: ANN001
        if edge.src == self.pursuit.node:
            if all((p in self.label) == v for p, v in goal.reach + goal.maintain):
                return 0.0
            if any(v for _, v in goal.maintain):
                return math.inf  # staying in a zone the robot is not in
        return one_zone(edge, goal)

    def step(self, label: set[str]):  # noqa: ANN201
        self.label = frozenset(label)
        return self.pursuit.step(label, self)


def test_patrol_goes_round_the_cycle_and_counts_each_lap() -> None:
    c = compile_formula("GF a & GF b", infinite=True)
    p = Pursuit(c)
    w = LabelAware(p)
    start = p.reset(set(), w)
    assert start.event is Event.STARTED and p.plan.loop is not None and not p.plan.cycle[0].stay
    edges = []
    for label in [set(), {"a"}, {"a"}, set(), {"b"}, {"b"}, set(), {"a"}, {"b"}, set(), {"a"}, {"b"}]:
        step = w.step(label)
        assert not step.done and step.event is not Event.OFF_PLAN, (label, step)  # the automaton never leaves the plan
        edges.append(step.edge)
    assert p.visits == 3  # one per a-then-b
    reached = [{q for q, v in s.goal.reach if v} for s in p.plan.cycle]
    assert {"a"} in reached and {"b"} in reached
    lap = edges[-4:]  # the last lap repeats the one before it: round and round the same cycle
    assert edges[-8:-4] == lap or edges[-6:-3] == edges[-3:]


def test_a_deviation_replans_from_where_the_automaton_is() -> None:
    # With label-blind weights the plan may leave the accepting node by an edge the label does not
    # take (both ways out cost the same); the automaton moves elsewhere and the pursuit replans
    # from there.
    c = compile_formula("GF a & GF b", infinite=True)
    p = Pursuit(c)
    p.reset(set(), one_zone)
    events = [p.step(label, one_zone) for label in [{"a"}, set(), {"b"}, {"b"}]]
    assert events[2].node in c.task_graph.accepting_nodes
    replans = p.replans
    assert events[3].event is Event.OFF_PLAN and not events[3].done and replans >= 1
    assert p.plan.steps[0].src == events[3].node and p.plan.loop is not None


def test_patrol_while_avoiding_keeps_the_avoid_literal_and_ends_at_the_sink() -> None:
    c = compile_formula("GF a & GF b & G !c", infinite=True)
    p = Pursuit(c)
    w = LabelAware(p)
    first = p.reset(set(), w)
    assert first.goal is not None and ("c", False) in first.goal.maintain
    assert all(("c", False) in s.goal.maintain for s in p.plan.steps if not s.epsilon)
    for label in [{"b"}, {"b"}, {"a"}, {"b"}]:
        assert not w.step(label).done
    assert p.visits >= 1
    assert w.step({"c"}).event is Event.VIOLATED


def test_stay_has_no_step_budget_and_a_premature_jump_falls_back() -> None:
    c = compile_formula("FG a", infinite=True)
    a = c.automaton
    p = Pursuit(c, edge_step_budget=2)
    p.reset(set(), one_zone)
    jumped = p.step({"a"}, one_zone)  # reach a, then the plan's ε-jump is taken at once
    assert jumped.event is Event.EDGE_DONE and jumped.node in a.buchi and jumped.goal == Goal.of(maintain={"a": True})
    assert p.base in a.initial_part and p.base != p.node
    for _ in range(10):
        assert p.step({"a"}, one_zone).event is Event.CONTINUE  # staying never times out
    assert p.visits == 11
    left = p.step(set(), one_zone)  # the jumped run dies; the run that never jumped is still alive
    assert left.event is Event.OFF_PLAN and not left.done and left.node == p.base and left.node in a.initial_part
    again = p.step({"a"}, one_zone)
    assert again.node in a.buchi and p.visits == 12


def test_stay_after_a_sequence_and_a_rejecting_sink() -> None:
    c = compile_formula("FG a & G !b", infinite=True)
    p = Pursuit(c)
    p.reset(set(), one_zone)
    assert p.step({"a"}, one_zone).node in c.automaton.buchi
    assert p.step({"b"}, one_zone).event is Event.VIOLATED


def test_a_stay_step_is_marked_and_carries_the_stay_edges_maintain_goal() -> None:
    from ltlx.explorer.pursuit import stay_as_reach

    c = compile_formula("FG a & G !b", infinite=True)
    p = Pursuit(c)
    p.reset(set(), one_zone)
    entered = p.step({"a"}, one_zone)
    assert entered.node in c.automaton.buchi and p.plan is not None and p.plan.steps[p.position].stay
    assert entered.stay and entered.goal == p.current[1] == Goal.of(maintain={"a": True, "b": False})
    assert stay_as_reach(entered.goal) == Goal.of(reach={"a": True}, maintain={"b": False})  # what stay_goal "reach" hands on
    assert not p.reset(set(), one_zone).stay


def test_stay_as_reach_moves_only_the_positive_maintain_literals_of_a_maintain_only_goal() -> None:
    from ltlx.explorer.pursuit import stay_as_reach

    assert stay_as_reach(Goal.of(maintain={"y": True, "j": False})) == Goal.of(reach={"y": True}, maintain={"j": False})
    for unchanged in (Goal.of(maintain={"j": False}), Goal.of(reach={"y": True}, maintain={"w": True})):
        assert stay_as_reach(unchanged) == unchanged


def test_no_plan_when_every_cycle_is_impossible() -> None:
    c = compile_formula("GF (a & b)", infinite=True)
    p = Pursuit(c)
    assert p.reset(set(), one_zone).event is Event.NO_PLAN
