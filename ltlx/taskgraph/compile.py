"""Formula text → automaton → task graph, the pipeline every ltlx command shares.

`compile_formula` is pure apart from its in-memory cache: the explorer compiles thousands of
hypotheses, many of them repeats, so compiled results are memoised by (normalised formula, goal
space). Errors are ValueError subclasses whose messages are one line and name the formula.

**Which formulas.** By default co-safe ones only (the explorer's hypotheses are co-safe, as in
the paper). With `infinite=True` (`ltlx compile`, evaluation suites) also infinite-horizon ones:

- co-safe formulas compile exactly as by default;
- any other LTL formula whose state-based Büchi automaton from Spot (`'Buchi', 'deterministic',
  'sbacc', 'complete'`) is deterministic compiles into a `buchi` automaton: recurrence and safety
  formulas such as `GF a & GF b`, `G(a -> F b)`, `GF a & G !c`, `G !c`;
- one whose automaton is semi-deterministic (deterministic after it reaches an accepting SCC)
  compiles into an `ldba` automaton with explicit ε-jumps (`ltlx.automaton.ldba`): persistence
  formulas such as `FG a`, `FG a & F(b & F c)`, `FG a & G !b`, and mixtures such as
  `G((a | b) -> F c) & FG(a | d)`;
- anything else (Spot's automaton is neither; it happens for some reactivity and nested
  formulas, e.g. `G(a U (!b & F(a W b)))`) is an `UnsupportedOmegaError` naming the formula's
  Manna–Pnueli class.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ltlx.automaton.analysis import NotLimitDeterministicError, from_omega, from_translation
from ltlx.automaton.ldba import LdbaTooLargeError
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
    "UnsupportedOmegaError",
    "cache_info",
    "clear_cache",
    "compile_formula",
]

ACCEPTED = (
    "ltlx accepts co-safe (guarantee) formulas, whose satisfaction is always witnessed by a finite "
    "prefix, e.g. 'F a', '!a U b', 'F(a & F b)'"
)


ACCEPTED_INFINITE = (
    "ltlx accepts co-safe formulas (e.g. 'F(a & F b)'), infinite-horizon formulas whose Büchi automaton "
    "is deterministic (e.g. 'GF a & GF b & G !c', 'G(a -> F b)') and ones that Spot makes limit-deterministic "
    "(e.g. 'FG a', 'FG a & F(b & F c)')"
)


class NotCoSafeError(ValueError):
    """The formula is valid LTL but not co-safe."""


class UnsupportedOmegaError(NotCoSafeError):
    """An infinite-horizon formula outside what ltlx compiles (neither a deterministic nor a
    limit-deterministic Büchi automaton, or one too large to build)."""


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
    infinite: bool = False,
    exclusive: Sequence[Sequence[str]] = (),
) -> CompiledFormula:
    """Compile a co-safe LTL formula into its automaton and task graph.

    propositions: if given, every proposition of the formula (after `aliases`) must be one of these.
    aliases: alternative spellings, e.g. {"j": "J"}; applied before checking and translating.
    infinite: also accept infinite-horizon formulas (module docstring).
    exclusive: groups of propositions of which at most one holds at a time (`EnvInfo.exclusive`);
    the task graph's goals are read under that fact (`build.build_task_graph`), the automaton is
    Spot's as always, so scoring is unchanged.
    Raises FormulaSyntaxError, UnsupportedFormulaError, NotCoSafeError (UnsupportedOmegaError
    with `infinite`), UnknownPropositionError.
    """
    parsed = spot_backend.parse(text)
    if aliases and any(p in aliases for p in parsed.propositions):
        parsed = spot_backend.parse(to_spot(rename(spot_backend.parse_tree(text), aliases)))
    if propositions is not None:
        unknown = [p for p in parsed.propositions if p not in set(propositions)]
        if unknown:
            raise UnknownPropositionError(text, unknown, sorted(propositions))
    groups = _formula_groups(exclusive, parsed.propositions)
    classes = [] if parsed.syntactic_guarantee else spot_backend.manna_pnueli_class(parsed.normalized).split()
    if classes and "guarantee" not in classes:
        article = "an" if classes[0][0] in "aeiou" else "a"
        if not infinite:
            raise NotCoSafeError(f"{text!r} is {article} {classes[0]} property, not co-safe; {ACCEPTED}")
        omega = _compile_omega if use_cache else _compile_omega.__wrapped__
        try:
            automaton, graph = omega(parsed.normalized, goal_space, groups)
        except NotLimitDeterministicError:
            raise UnsupportedOmegaError(
                f"{text!r} is {article} {classes[0]} property whose Büchi automaton is neither deterministic nor "
                f"limit-deterministic; {ACCEPTED_INFINITE}"
            ) from None
        except LdbaTooLargeError as err:
            raise UnsupportedOmegaError(f"{text!r} is {article} {classes[0]} property too large to compile ({err}); {ACCEPTED_INFINITE}") from None
        return CompiledFormula(text, parsed.normalized, parsed.propositions, automaton, graph)
    build = _compile_normalized if use_cache else _compile_normalized.__wrapped__
    automaton, graph = build(parsed.normalized, goal_space, groups)
    return CompiledFormula(
        formula=text,
        normalized=parsed.normalized,
        propositions=parsed.propositions,
        automaton=automaton,
        task_graph=graph,
    )


def _formula_groups(exclusive: Sequence[Sequence[str]], propositions: Sequence[str]) -> tuple[tuple[str, ...], ...]:
    """The exclusive groups restricted to the formula's propositions, those with two or more left
    (one proposition alone excludes nothing), sorted: the cache key stays the same for every
    formula the groups do not touch."""
    present = set(propositions)
    groups = (tuple(sorted(present.intersection(group))) for group in exclusive)
    return tuple(sorted(g for g in groups if len(g) > 1))


@functools.lru_cache(maxsize=8192)
def _compile_normalized(normalized: str, goal_space: GoalSpace, exclusive: tuple[tuple[str, ...], ...] = ()) -> tuple[Automaton, TaskGraph]:
    automaton = from_translation(spot_backend.translate(normalized))
    return automaton, build_task_graph(automaton, goal_space, exclusive)


@functools.lru_cache(maxsize=1024)
def _compile_omega(normalized: str, goal_space: GoalSpace, exclusive: tuple[tuple[str, ...], ...] = ()) -> tuple[Automaton, TaskGraph]:
    automaton = from_omega(spot_backend.translate_omega(normalized))
    return automaton, build_task_graph(automaton, goal_space, exclusive)


def cache_info() -> functools._CacheInfo:
    return _compile_normalized.cache_info()


def clear_cache() -> None:
    _compile_normalized.cache_clear()
    _compile_omega.cache_clear()
