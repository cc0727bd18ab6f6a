"""The progressed formula as a graph for the R-GCN (spec baselines.md §3.4).

One node per operator or proposition occurrence; node feature = one category out of
7 operators (and, or, not, next, eventually, always, until), true, false and the env's
propositions, padded to at least 22 categories (LTL2Action's text size max(22, |AP| + 10)).
Edges point child → parent, plus a self-loop on every node, with 4 edge types: self, arg (the
operand of a unary operator), arg1 and arg2 (left/right operand of a binary operator). ltlx's
n-ary And/Or are read as right-nested binary operators, as LTL2Action's tuples are:
And(a, b, c) = and(a, and(b, c)).

Example: `!a U b` → nodes [until, not, a, b] (ids 0..3, root 0); edges (src → dst, type):
self-loops 0→0, 1→1, 2→2, 3→3 (self), 1→0 (arg1), 3→0 (arg2), 2→1 (arg).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch

from ltlx.ltl.formula import Formula

OPERATORS = ("And", "Or", "Not", "X", "F", "G", "U")
CONSTANTS = ("tt", "ff")
MIN_CATEGORIES = 22
EDGE_SELF, EDGE_ARG, EDGE_ARG1, EDGE_ARG2 = 0, 1, 2, 3
NUM_EDGE_TYPES = 4


@dataclass(frozen=True, slots=True)
class Vocabulary:
    """Node categories for one env's propositions."""

    propositions: tuple[str, ...]

    @property
    def size(self) -> int:
        return max(MIN_CATEGORIES, len(OPERATORS) + len(CONSTANTS) + len(self.propositions), len(self.propositions) + 10)

    def category(self, node: Formula) -> int:
        if node.kind in OPERATORS:
            return OPERATORS.index(node.kind)
        if node.kind in CONSTANTS:
            return len(OPERATORS) + CONSTANTS.index(node.kind)
        if node.kind == "ap":
            try:
                return len(OPERATORS) + len(CONSTANTS) + self.propositions.index(node.name)
            except ValueError:
                raise KeyError(f"proposition {node.name!r} is not one of {self.propositions}") from None
        raise ValueError(f"operator {node.kind} is outside LTL2Action's grammar")


@dataclass(frozen=True, slots=True)
class FormulaGraph:
    """A batch of formula graphs (one graph is a batch of one)."""

    categories: torch.Tensor
    """Node categories, long (n,)."""
    src: torch.Tensor
    dst: torch.Tensor
    edge_type: torch.Tensor
    """Edges, long (m,) each."""
    roots: torch.Tensor
    """The root node of each graph, long (num_graphs,)."""

    @property
    def num_nodes(self) -> int:
        return int(self.categories.shape[0])


def build_graph(f: Formula, vocab: Vocabulary) -> FormulaGraph:
    """Nodes in depth-first pre-order (root 0); see the module docstring."""
    cats: list[int] = []
    edges: list[tuple[int, int, int]] = []

    def visit(node: Formula) -> int:
        me = len(cats)
        cats.append(vocab.category(node))
        edges.append((me, me, EDGE_SELF))
        args = node.args
        if node.kind in ("And", "Or") and len(args) > 2:
            args = (args[0], Formula(node.kind, args[1:]))
        if len(args) == 1:
            edges.append((visit(args[0]), me, EDGE_ARG))
        elif len(args) == 2:
            edges.append((visit(args[0]), me, EDGE_ARG1))
            edges.append((visit(args[1]), me, EDGE_ARG2))
        return me

    visit(f)
    e = torch.tensor(edges, dtype=torch.long)
    return FormulaGraph(torch.tensor(cats, dtype=torch.long), e[:, 0], e[:, 1], e[:, 2], torch.zeros(1, dtype=torch.long))


def batch_graphs(graphs: Sequence[FormulaGraph]) -> FormulaGraph:
    """One disjoint union; node ids of graph k are shifted by the nodes of graphs 0..k-1."""
    offsets = torch.tensor([0] + [g.num_nodes for g in graphs[:-1]], dtype=torch.long).cumsum(0)
    return FormulaGraph(
        categories=torch.cat([g.categories for g in graphs]),
        src=torch.cat([g.src + o for g, o in zip(graphs, offsets, strict=True)]),
        dst=torch.cat([g.dst + o for g, o in zip(graphs, offsets, strict=True)]),
        edge_type=torch.cat([g.edge_type for g in graphs]),
        roots=torch.cat([g.roots + o for g, o in zip(graphs, offsets, strict=True)]),
    )


def permute_nodes(g: FormulaGraph, order: torch.Tensor) -> FormulaGraph:
    """The same graph with its nodes stored in another order: new node k is old node order[k]."""
    new_id = torch.empty_like(order)
    new_id[order] = torch.arange(len(order))
    return FormulaGraph(g.categories[order], new_id[g.src], new_id[g.dst], g.edge_type, new_id[g.roots])
