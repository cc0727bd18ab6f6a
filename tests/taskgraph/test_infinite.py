"""Infinite-horizon formulas compile into task graphs with accepting nodes, stays, ε-edges and
accepting cycles; co-safe formulas compile exactly as before; unsupported ones name their class."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
import yaml

from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.compile import NotCoSafeError, UnsupportedOmegaError, compile_formula
from ltlx.taskgraph.export import compiled_to_json, task_graph_to_dot
from ltlx.taskgraph.goals import Goal, GoalSpace
from ltlx.taskgraph.plan import lasso_path

pytestmark = pytest.mark.spot

ROOT = Path(__file__).resolve().parents[2]
DIGESTS = Path(__file__).resolve().parent / "golden" / "cosafe_compile_digests.json"
EXTRA_COSAFE = ["!y U (w & (!j U r))", "F a", "!a U b", "F(a & F b)", "(a U b) | G false", "F a & F b & F c", "a U (b U c)", "X a",
                "F(a & X F b)", "!a U (b | c)", "(!a & !b) U (c & F d)"]  # fmt: skip


def _graph(text: str):  # noqa: ANN202
    return compile_formula(text, infinite=True).task_graph


def test_gf_a_accepting_node_and_cycle() -> None:
    c = compile_formula("GF a", infinite=True)
    g = c.task_graph
    assert g.acceptance == "buchi" and g.goal_nodes == frozenset() and len(g.accepting_nodes) == 1
    (acc,) = g.accepting_nodes
    other = 1 - acc
    # Staying in a is an accepting cycle by itself; so is leaving a and coming back.
    assert g.edge(acc, acc).stay and g.edge(acc, acc).goals == (Goal.of(maintain={"a": True}),)
    assert g.accepting_cycle_edges == {(acc, acc), (acc, other), (other, acc)}
    assert g.goal_reachable()


def test_gf_a_and_gf_b_cycle_alternates() -> None:
    c = compile_formula("GF a & GF b", infinite=True)
    g = c.task_graph
    (acc,) = g.accepting_nodes
    # After b (in the accepting node), reach a and then b again: a cycle through other nodes.
    after_b = c.automaton.step(acc, {"b"})
    after_a = c.automaton.step(after_b, {"a"})
    assert after_b != acc and c.automaton.step(after_a, {"b"}) == acc
    assert {(acc, after_b), (after_b, after_a), (after_a, acc)} <= g.accepting_cycle_edges
    assert g.rejecting == frozenset()


def test_g_not_c_is_a_maintain_constraint_on_every_plannable_edge() -> None:
    c = compile_formula("GF a & GF b & G !c", infinite=True)
    g = c.task_graph
    assert len(g.accepting_nodes) == 1 and len(g.rejecting) == 1
    plannable = [e for e in g.edges if not e.violation]
    assert plannable and all(("c", False) in goal.maintain for e in plannable for goal in e.goals)
    assert all(e.dst in g.rejecting for e in g.edges if e.violation)
    assert not {e for e in g.accepting_cycle_edges if e[1] in g.rejecting}


def test_fg_a_is_planned_through_an_epsilon_jump_into_a_stay() -> None:
    c = compile_formula("FG a", infinite=True)
    g = c.task_graph
    assert g.acceptance == "ldba"
    (jump,) = [e for e in g.edges if e.epsilon]
    assert jump.goals == () and not jump.violation and jump.dst in g.accepting_nodes
    assert g.node(jump.dst).label == "a"  # a jump arrives with the label that brought the run to its source
    assert g.accepting_cycle_edges == {(jump.dst, jump.dst)}
    plan = lasso_path(g)
    assert plan is not None and [s.epsilon for s in plan.steps] == [False, True, False]
    assert plan.steps[0].goal == Goal.of(reach={"a": True}) and plan.cycle[0].stay


def test_fg_a_after_a_sequence_reaches_b_then_c_before_the_stay() -> None:
    c = compile_formula("FG a & F(b & F c)", infinite=True)
    g, a = c.task_graph, c.automaton
    assert g.acceptance == "ldba" and len(g.accepting_nodes) == 1
    (acc,) = g.accepting_nodes
    assert g.edge(acc, acc).stay and g.accepting_cycle_edges == {(acc, acc)}
    # The jump into the stay is offered only once b and then c were seen (and a holds).
    node = a.step(a.step(a.step(a.initial, set()), {"b"}), {"a", "c"})
    assert acc in a.epsilon_targets(node)
    assert not any(acc in a.epsilon_targets(q) for q in (a.step(a.initial, {"a"}), a.step(a.initial, {"a", "c"})))


def test_unsupported_formula_names_its_class_and_what_is_supported() -> None:
    with pytest.raises(UnsupportedOmegaError) as info:
        compile_formula("G(a U (!b & F(a W b)))", infinite=True)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("'G(a U (!b & F(a W b)))' is a reactivity property whose Büchi automaton is neither deterministic nor limit-deterministic")
    assert "co-safe formulas" in message and "'FG a'" in message and "'GF a & GF b & G !c'" in message
    assert isinstance(info.value, NotCoSafeError)


def test_without_infinite_the_co_safe_only_error_is_unchanged() -> None:
    with pytest.raises(NotCoSafeError, match="'GF a' is a recurrence property, not co-safe; ltlx accepts co-safe"):
        compile_formula("GF a")


def test_safety_formula_with_a_dba_compiles() -> None:
    g = _graph("G !y")
    (acc,) = g.accepting_nodes
    assert g.edge(acc, acc).goals == (Goal.of(maintain={"y": False}),) and len(g.rejecting) == 1


def _cosafe_formulas() -> list[tuple[str, str | None]]:
    out = []
    for path in sorted((ROOT / "ltlx" / "registry" / "suites").glob("*.yaml")):
        for suite in yaml.safe_load(path.read_text())["suites"].values():
            out += [(t["formula"], suite["env"]) for t in suite["tasks"] if "infinite" not in path.name]
    return list(dict.fromkeys(out + [(f, None) for f in EXTRA_COSAFE]))


def test_co_safe_json_and_dot_are_byte_identical_to_the_recorded_ones() -> None:
    # Recorded digests of `compile --format json` and `--format dot` for every co-safe suite formula:
    # their output and node ids must not change, with or without `infinite=True`.
    recorded = json.loads(DIGESTS.read_text())
    checked = 0
    for text, env in _cosafe_formulas():
        info = ENVS[env] if env else None
        kwargs = {"propositions": info.propositions, "aliases": dict(info.aliases)} if info else {}
        for space in (GoalSpace.FULL, GoalSpace.REACH_MAINTAIN_NEG):
            for infinite in (False, True):
                c = compile_formula(text, space, infinite=infinite, **kwargs)
                # Spot prints commutative operands in an order that depends on its process history,
                # so the normalised text (and the DOT title that shows it) is left out; everything
                # else must match to the byte.
                data = compiled_to_json(c) | {"normalized": "<normalized>"}
                dot = "\n".join(line for line in task_graph_to_dot(c).splitlines() if not line.startswith("  label="))
                digest = hashlib.sha256((json.dumps(data, sort_keys=True) + "\n" + dot).encode()).hexdigest()
                assert recorded[f"{text} | {env} | {space.value}"] == digest, (text, env, space, infinite)
            checked += 1
    assert checked == len(recorded)


def test_infinite_json_and_dot_mark_accepting_nodes_cycles_stays_and_jumps() -> None:
    c = compile_formula("FG a & G !b", infinite=True)
    data = compiled_to_json(c)
    a, g = data["automaton"], data["task_graph"]
    assert a["acceptance"] == "ldba" and a["accepting"] == [] and len(a["buchi"]) == 1 and a["epsilon"]
    assert g["acceptance"] == "ldba" and g["accepting_nodes"] == a["buchi"] and g["goal_nodes"] == []
    stay = [e for e in g["edges"] if e["stay"]]
    assert len(stay) == 1 and stay[0]["accepting_cycle"] and stay[0]["goals"] == [{"reach": {}, "maintain": {"a": True, "b": False}}]
    assert [e["epsilon"] for e in g["edges"]].count(True) == len(a["epsilon"])
    assert g["accepting_cycle_edges"] == [[stay[0]["src"], stay[0]["dst"]]]
    dot = task_graph_to_dot(c)
    assert "ldba (infinite horizon)" in dot and "style=dotted" in dot and "darkgreen" in dot and "stay: maintain(a & !b)" in dot
    assert f"n{stay[0]['src']} [label=\"{stay[0]['src']}\"" in dot and "doublecircle" in dot
