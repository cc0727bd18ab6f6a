"""Compiled formulas as JSON-ready dicts and Graphviz text (pure)."""

from __future__ import annotations

from typing import Any

from ltlx.automaton.model import Automaton
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.model import TaskGraph


def automaton_to_json(a: Automaton) -> dict[str, Any]:
    return {
        "num_states": a.num_states,
        "initial": a.initial,
        "accepting": sorted(a.accepting),
        "rejecting": sorted(a.rejecting),
        "edges": [
            {"src": e.src, "dst": e.dst, "guard": e.guard, "cubes": [dict(c) for c in e.cubes]}
            for e in a.edges
        ],
    }


def task_graph_to_json(g: TaskGraph) -> dict[str, Any]:
    return {
        "goal_space": g.goal_space.value,
        "initial": g.initial,
        "goal_nodes": sorted(g.goal_nodes),
        "nodes": [{"id": n.id, "label": n.label} for n in g.nodes],
        "edges": [
            {"src": e.src, "dst": e.dst, "violation": e.violation, "goals": [goal.to_json() for goal in e.goals]}
            for e in g.edges
        ],
    }


def compiled_to_json(c: CompiledFormula) -> dict[str, Any]:
    """The `ltlx compile --format json` object (a stable shape that scripts read; node ids = state numbers)."""
    return {
        "formula": c.formula,
        "normalized": c.normalized,
        "propositions": list(c.propositions),
        "automaton": automaton_to_json(c.automaton),
        "task_graph": task_graph_to_json(c.task_graph),
    }


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def task_graph_to_dot(c: CompiledFormula, weights: dict[tuple[int, int], float] | None = None) -> str:
    """Graphviz text in the style of the paper's Figure 2.

    Plannable edges are solid and labelled with their goals (one per line: the disjunction l_e);
    violation edges and edges whose goals were all dropped are dashed. Goal nodes are double circles,
    rejecting nodes grey, the initial node has an arrow from nowhere.
    """
    g = c.task_graph
    lines = [
        "digraph task_graph {",
        "  rankdir=LR;",
        f"  label={_quote(c.normalized + '  [goal space: ' + g.goal_space.value + ']')};",
        '  node [shape=circle, fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10];',
        "  __start [shape=point];",
        f"  __start -> n{g.initial};",
    ]
    for n in g.nodes:
        attrs = [f"label={_quote(str(n.id))}", f"tooltip={_quote('l_n: ' + n.label)}"]
        if n.id in g.goal_nodes:
            attrs.append("shape=doublecircle")
        if n.id in g.rejecting:
            attrs.append("style=filled, fillcolor=lightgrey")
        lines.append(f"  n{n.id} [{', '.join(attrs)}];")
    for e in g.edges:
        text = "\n".join(str(goal) for goal in e.goals)
        if weights and (e.src, e.dst) in weights:
            text += f"\nw = {weights[(e.src, e.dst)]:.3g}"
        style = ', style=dashed, color=red' if e.violation else ""
        lines.append(f"  n{e.src} -> n{e.dst} [label={_quote(text)}{style}];")
    dropped_edges = sorted({(d.src, d.dst) for d in g.dropped} - {(e.src, e.dst) for e in g.edges})
    for src, dst in dropped_edges:
        reasons = sorted({d.reason for d in g.dropped if (d.src, d.dst) == (src, dst)})
        lines.append(f"  n{src} -> n{dst} [label={_quote('dropped: ' + '; '.join(reasons))}, style=dashed, color=grey];")
    lines.append("}")
    return "\n".join(lines) + "\n"
