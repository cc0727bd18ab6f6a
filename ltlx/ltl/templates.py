"""The LTL templates the explorer fills with goals (Appendix B.1 and the list after Algorithm 2).

Each template is data: a name, its arity, and a pattern in Spot syntax with placeholders
{p1}, {p2}, ... . `fill` substitutes *propositional formulas* (a proposition, a literal, or a
conjunction such as "a & !b"), always parenthesised, so the explorer can fill templates with
multi-literal goals as well as with single propositions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType


@dataclass(frozen=True, slots=True)
class Template:
    name: str
    family: str
    arity: int
    pattern: str

    def fill(self, args: Sequence[str]) -> str:
        if len(args) != self.arity:
            raise ValueError(f"template {self.name!r} takes {self.arity} arguments, got {len(args)}")
        return self.pattern.format(**{f"p{i + 1}": _atom(a) for i, a in enumerate(args)})


def _atom(arg: str) -> str:
    arg = arg.strip()
    if not arg:
        raise ValueError("template arguments must be non-empty")
    return arg if arg.replace("_", "a").isalnum() else f"({arg})"


# The patterns exactly as the paper prints them. Note the paper's 3-goal strict template ends in a
# plain F (F(p1 & XF(p2 & F(p3)))), unlike its 2-, 4- and 5-goal siblings; it is kept as printed.
_PATTERNS: tuple[tuple[str, str, str], ...] = (
    ("sequence-1", "sequence", "F({p1})"),
    ("sequence-2", "sequence", "F({p1} & F({p2}))"),
    ("sequence-3", "sequence", "F({p1} & F({p2} & F({p3})))"),
    ("sequence-4", "sequence", "F({p1} & F({p2} & F({p3} & F({p4}))))"),
    ("sequence-5", "sequence", "F({p1} & F({p2} & F({p3} & F({p4} & F({p5})))))"),
    ("strict-sequence-2", "strict-sequence", "F({p1} & XF({p2}))"),
    ("strict-sequence-3", "strict-sequence", "F({p1} & XF({p2} & F({p3})))"),
    ("strict-sequence-4", "strict-sequence", "F({p1} & XF({p2} & XF({p3} & XF({p4}))))"),
    ("strict-sequence-5", "strict-sequence", "F({p1} & XF({p2} & XF({p3} & XF({p4} & XF({p5})))))"),
    # After Algorithm 2: "!p2 U p1 ∧ F(p2)", read as (!p2 U p1) & F(p2): reach p1 before p2, then p2.
    ("chained-until-2", "chained-until", "(!{p2} U {p1}) & F({p2})"),
    ("chained-until-3", "chained-until", "(!{p2} U {p1}) & (!{p3} U {p2}) & F({p3})"),
    ("chained-until-4", "chained-until", "(!{p2} U {p1}) & (!{p3} U {p2}) & (!{p4} U {p3}) & F({p4})"),
    ("chained-until-5", "chained-until", "(!{p2} U {p1}) & (!{p3} U {p2}) & (!{p4} U {p3}) & (!{p5} U {p4}) & F({p5})"),
    # Not in the paper: each goal, once reached, is kept until the next one holds. A sequence
    # F(p1 & F(p2)) lets the agent undo p1 on the way (drop the key it fetched); here the edge
    # towards p2 is reach(p2) ∧ maintain(p1), the shape of tasks whose later goals need what the
    # earlier ones brought about (carry the key to its door).
    ("hold-2", "hold", "F({p1} & ({p1} U {p2}))"),
    ("hold-3", "hold", "F({p1} & ({p1} U ({p2} & ({p2} U {p3}))))"),
    ("hold-4", "hold", "F({p1} & ({p1} U ({p2} & ({p2} U ({p3} & ({p3} U {p4}))))))"),
)



def _arity(pattern: str) -> int:
    """The number of distinct placeholders {p1}, {p2}, ... in a pattern."""
    return len({part.split("}")[0] for part in pattern.split("{p")[1:]})


_ALL = [Template(name, family, _arity(pattern), pattern) for name, family, pattern in _PATTERNS]

TEMPLATES: Mapping[str, Template] = MappingProxyType({t.name: t for t in _ALL})
"""Every template by name: sequence-1..5, strict-sequence-2..5 (B.1), chained-until-2..5, hold-2..4."""

PAPER_TEMPLATES: tuple[str, ...] = tuple(t.name for t in _ALL if t.family != "hold")
"""The templates the paper names (the default of `task_graph.templates`)."""


def template(name: str) -> Template:
    if name not in TEMPLATES:
        raise KeyError(f"unknown template {name!r}; known: {', '.join(TEMPLATES)}")
    return TEMPLATES[name]
