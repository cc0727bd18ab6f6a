"""Compiled formulas as JSON-ready dicts and Graphviz text (pure).

Co-safe formulas export exactly the keys listed in the README. Infinite-horizon ones add, to the
automaton: `acceptance` ("buchi" or "ldba"), `buchi` (states on accepting cycles), `epsilon`
(an LDBA's jumps) and `initial_part`; to the task graph: `acceptance`, `accepting_nodes`,
`accepting_cycle_edges`, and per edge `epsilon`, `stay` and `accepting_cycle`.
"""

from __future__ import annotations

from typing import Any

from ltlx.automaton.model import Automaton
from ltlx.taskgraph.compile import CompiledFormula
from ltlx.taskgraph.model import TaskEdge, TaskGraph


def automaton_to_json(a: Automaton) -> dict[str, Any]:
    out: dict[str, Any] = {
        "num_states": a.num_states,
        "initial": a.initial,
        "accepting": sorted(a.accepting),
        "rejecting": sorted(a.rejecting),
        "edges": [
            {"src": e.src, "dst": e.dst, "guard": e.guard, "cubes": [dict(c) for c in e.cubes]}
            for e in a.edges
        ],
    }
    if a.infinite:
        out |= {
            "acceptance": a.acceptance,
            "buchi": sorted(a.buchi),
            "epsilon": [{"src": src, "dst": dst} for src, dst in a.epsilon],
            "initial_part": sorted(a.initial_part),
        }
    return out


def task_graph_to_json(g: TaskGraph) -> dict[str, Any]:
    def edge(e: TaskEdge) -> dict[str, Any]:
        out: dict[str, Any] = {"src": e.src, "dst": e.dst, "violation": e.violation, "goals": [goal.to_json() for goal in e.goals]}
        if g.infinite:
            out |= {"epsilon": e.epsilon, "stay": e.stay, "accepting_cycle": (e.src, e.dst) in g.accepting_cycle_edges}
        return out

    out: dict[str, Any] = {
        "goal_space": g.goal_space.value,
        "initial": g.initial,
        "goal_nodes": sorted(g.goal_nodes),
        "nodes": [{"id": n.id, "label": n.label} for n in g.nodes],
        "edges": [edge(e) for e in g.edges],
    }
    if g.exclusive:
        out["exclusive"] = [list(group) for group in g.exclusive]
    if g.infinite:
        out |= {
            "acceptance": g.acceptance,
            "accepting_nodes": sorted(g.accepting_nodes),
            "accepting_cycle_edges": [list(e) for e in sorted(g.accepting_cycle_edges)],
        }
    return out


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
    rejecting nodes grey, the initial node has an arrow from nowhere. Infinite-horizon graphs:
    accepting nodes are double circles, edges on accepting cycles (stays included) dark green and
    bold, ε-jumps dotted and labelled ε.
    """
    g = c.task_graph
    kind = f", {g.acceptance} (infinite horizon)" if g.infinite else ""
    kind += "".join(f", at most one of {', '.join(group)}" for group in g.exclusive)
    lines = [
        "digraph task_graph {",
        "  rankdir=LR;",
        f"  label={_quote(c.normalized + '  [goal space: ' + g.goal_space.value + kind + ']')};",
        '  node [shape=circle, fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10];',
        "  __start [shape=point];",
        f"  __start -> n{g.initial};",
    ]
    for n in g.nodes:
        attrs = [f"label={_quote(str(n.id))}", f"tooltip={_quote('l_n: ' + n.label)}"]
        if n.id in g.goal_nodes or n.id in g.accepting_nodes:
            attrs.append("shape=doublecircle")
        if n.id in g.rejecting:
            attrs.append("style=filled, fillcolor=lightgrey")
        lines.append(f"  n{n.id} [{', '.join(attrs)}];")
    for e in g.edges:
        text = "ε" if e.epsilon else "\n".join(("stay: " if e.stay else "") + str(goal) for goal in e.goals)
        if weights and (e.src, e.dst) in weights:
            text += f"\nw = {weights[(e.src, e.dst)]:.3g}"
        style = ', style=dashed, color=red' if e.violation else ""
        if not e.violation and e.epsilon:
            style = ", style=dotted"
        if (e.src, e.dst) in g.accepting_cycle_edges:
            style += ", color=darkgreen, penwidth=2"
        lines.append(f"  n{e.src} -> n{e.dst} [label={_quote(text)}{style}];")
    dropped_edges = sorted({(d.src, d.dst) for d in g.dropped} - {(e.src, e.dst) for e in g.edges})
    for src, dst in dropped_edges:
        reasons = sorted({d.reason for d in g.dropped if (d.src, d.dst) == (src, dst)})
        lines.append(f"  n{src} -> n{dst} [label={_quote('dropped: ' + '; '.join(reasons))}, style=dashed, color=grey];")
    lines.append("}")
    return "\n".join(lines) + "\n"
