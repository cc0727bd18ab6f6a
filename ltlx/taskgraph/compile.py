"""Formula text → automaton → task graph, the pipeline every ltlx command shares.

`compile_formula` is pure apart from its in-memory cache: the explorer compiles thousands of
hypotheses, many of them repeats, so compiled results are memoised by (normalised formula, goal
space). Errors are ValueError subclasses whose messages are one line and name the formula.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ltlx.automaton.analysis import from_translation
from ltlx.automaton.model import Automaton
from ltlx.ltl import spot_backend
from ltlx.ltl.formula import rename, to_spot
from ltlx.ltl.spot_backend import FormulaSyntaxError, UnsupportedFormulaError
from ltlx.taskgraph.build import build_task_graph
from ltlx.taskgraph.goals import GoalSpace
from ltlx.taskgraph.model import TaskGraph

__all__ = [
    "CompiledFormula",
    "FormulaSyntaxError",
    "NotCoSafeError",
    "UnknownPropositionError",
    "UnsupportedFormulaError",
    "cache_info",
    "clear_cache",
    "compile_formula",
]

ACCEPTED = (
    "ltlx accepts co-safe (guarantee) formulas, whose satisfaction is always witnessed by a finite "
    "prefix, e.g. 'F a', '!a U b', 'F(a & F b)'"
)


class NotCoSafeError(ValueError):
    """The formula is valid LTL but not co-safe."""


class UnknownPropositionError(ValueError):
    """The formula names propositions the environment does not have."""

    def __init__(self, formula: str, unknown: Sequence[str], valid: Sequence[str]) -> None:
        super().__init__(
            f"{formula!r} uses unknown proposition{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(unknown)}; valid propositions: {', '.join(valid)}"
        )
        self.unknown, self.valid = tuple(unknown), tuple(valid)


@dataclass(frozen=True, slots=True)
class CompiledFormula:
    formula: str
    """The text as given."""
    normalized: str
    """Spot's printing of the formula (after proposition aliases are resolved)."""
    propositions: tuple[str, ...]
    automaton: Automaton
    task_graph: TaskGraph


def compile_formula(
    text: str,
    goal_space: GoalSpace = GoalSpace.FULL,
    *,
    propositions: Sequence[str] | None = None,
    aliases: Mapping[str, str] | None = None,
    use_cache: bool = True,
) -> CompiledFormula:
    """Compile a co-safe LTL formula into its automaton and task graph.

    propositions: if given, every proposition of the formula (after `aliases`) must be one of these.
    aliases: alternative spellings, e.g. {"j": "J"}; applied before checking and translating.
    Raises FormulaSyntaxError, UnsupportedFormulaError, NotCoSafeError, UnknownPropositionError.
    """
    parsed = spot_backend.parse(text)
    if aliases and any(p in aliases for p in parsed.propositions):
        parsed = spot_backend.parse(to_spot(rename(spot_backend.parse_tree(text), aliases)))
    if propositions is not None:
        unknown = [p for p in parsed.propositions if p not in set(propositions)]
        if unknown:
            raise UnknownPropositionError(text, unknown, sorted(propositions))
    classes = [] if parsed.syntactic_guarantee else spot_backend.manna_pnueli_class(parsed.normalized).split()
    if classes and "guarantee" not in classes:
        article = "an" if classes[0][0] in "aeiou" else "a"
        raise NotCoSafeError(f"{text!r} is {article} {classes[0]} property, not co-safe; {ACCEPTED}")
    build = _compile_normalized if use_cache else _compile_normalized.__wrapped__
    automaton, graph = build(parsed.normalized, goal_space)
    return CompiledFormula(
        formula=text,
        normalized=parsed.normalized,
        propositions=parsed.propositions,
        automaton=automaton,
        task_graph=graph,
    )


@functools.lru_cache(maxsize=8192)
def _compile_normalized(normalized: str, goal_space: GoalSpace) -> tuple[Automaton, TaskGraph]:
    automaton = from_translation(spot_backend.translate(normalized))
    return automaton, build_task_graph(automaton, goal_space)


def cache_info() -> functools._CacheInfo:
    return _compile_normalized.cache_info()


def clear_cache() -> None:
    _compile_normalized.cache_clear()
