"""The one module of ltlx that imports Spot.

Everything Spot returns is converted here into plain frozen data — formula trees
(`ltlx.ltl.formula.Formula`), cubes of literals, integers — so that no BDD, `bdd_dict` or SWIG
object escapes. Gotchas handled here (`../shared/spec/baselines.md` §6.1): `'deterministic'` is only
a preference, so determinism is checked on the result; acceptance marks are read per edge and
never interpreted as "the task is done" (that is derived semantically in `ltlx.automaton`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import spot
from spot import buddy

from ltlx.ltl.formula import Formula, ap, op
from ltlx.types import Cube

_KIND_MAP = {
    "Not": "Not", "X": "X", "F": "F", "G": "G", "U": "U", "R": "R", "W": "W", "M": "M",
    "Implies": "Implies", "Equiv": "Equiv", "Xor": "Xor", "And": "And", "Or": "Or",
}  # fmt: skip


class FormulaSyntaxError(ValueError):
    """Spot could not parse the text; `column` is 0-based, `length` the span Spot underlined."""

    def __init__(self, text: str, column: int, length: int, reason: str) -> None:
        super().__init__(f"syntax error at column {column + 1}: {reason}")
        self.text, self.column, self.length, self.reason = text, column, length, reason


class UnsupportedFormulaError(ValueError):
    """Spot parsed the text, but ltlx cannot use it (PSL/SERE operators, empty word, ...)."""


@dataclass(frozen=True, slots=True)
class ParsedFormula:
    text: str
    normalized: str
    """Spot's printing of the parsed formula (after its trivial rewritings)."""
    tree: Formula
    propositions: tuple[str, ...]
    syntactic_guarantee: bool
    manna_pnueli_class: str
    """Spot's semantic class: guarantee, safety, obligation, persistence, recurrence, reactivity."""


@dataclass(frozen=True, slots=True)
class TranslatedEdge:
    src: int
    dst: int
    guard: str
    """Spot's text of the edge label, e.g. "!j & !r & w & !y"."""
    cubes: tuple[Cube, ...]
    """The label as an irredundant sum of products (minato_isop), each cube sorted."""
    buchi: bool
    """The edge carries the Büchi acceptance mark."""


@dataclass(frozen=True, slots=True)
class TranslatedAutomaton:
    """A deterministic, complete Büchi automaton with transition-based acceptance, as plain data."""

    propositions: tuple[str, ...]
    num_states: int
    initial: int
    edges: tuple[TranslatedEdge, ...]


_ERROR_BLOCK = re.compile(r">>> (?P<text>.*)\n(?P<caret>\s*\^+)\n(?P<reason>.*)")


def parse(text: str) -> ParsedFormula:
    """Parse LTL in Spot syntax; raise FormulaSyntaxError with the position of the first error."""
    if not text.strip():
        raise FormulaSyntaxError(text, 0, 1, "empty formula")
    try:
        f = spot.formula(text)
    except SyntaxError as err:
        match = _ERROR_BLOCK.search(str(err))
        if match is None:
            raise FormulaSyntaxError(text, 0, 1, str(err).strip().splitlines()[-1]) from None
        caret = match["caret"]
        column = len(caret) - len(caret.lstrip()) - len(">>> ")
        length = len(caret.strip())
        raise FormulaSyntaxError(text, max(column, 0), length, match["reason"].strip()) from None
    if not f.is_ltl_formula():
        raise UnsupportedFormulaError(f"{text!r} uses PSL/SERE operators; ltlx accepts LTL only")
    return ParsedFormula(
        text=text,
        normalized=str(f),
        tree=_to_tree(f),
        propositions=tuple(sorted(p.ap_name() for p in spot.atomic_prop_collect(f))),
        syntactic_guarantee=bool(f.is_syntactic_guarantee()),
        manna_pnueli_class=str(spot.mp_class(f, "v")),
    )


def _to_tree(f: spot.formula) -> Formula:
    kind = f.kindstr()
    if kind == "ap":
        return ap(f.ap_name())
    if kind == "tt":
        return Formula("tt")
    if kind == "ff":
        return Formula("ff")
    if kind not in _KIND_MAP:
        raise UnsupportedFormulaError(f"operator {kind!r} in {f} is not supported by ltlx")
    return op(_KIND_MAP[kind], *(_to_tree(c) for c in f))


def translate(text: str) -> TranslatedAutomaton:
    """Translate a formula (Spot syntax) into a deterministic, complete Büchi automaton.

    Raises ValueError if Spot's result is not deterministic (the preference is not a guarantee).
    """
    f = spot.formula(text)
    aut = spot.translate(f, "Buchi", "deterministic", "complete")
    if not spot.is_deterministic(aut):
        raise ValueError(f"Spot returned a nondeterministic automaton for {text!r}")
    if aut.num_sets() > 1:
        raise ValueError(f"Spot returned {aut.num_sets()} acceptance sets for {text!r}; expected Büchi")
    bdict = aut.get_dict()
    names = {bdict.varnum(a): a.ap_name() for a in aut.ap()}
    accepting_marks = aut.acc()
    edges = []
    for s in range(aut.num_states()):
        for e in aut.out(s):
            edges.append(
                TranslatedEdge(
                    src=int(e.src),
                    dst=int(e.dst),
                    guard=_guard_text(spot.bdd_format_formula(bdict, e.cond)),
                    cubes=_cubes(e.cond, names),
                    buchi=bool(accepting_marks.accepting(e.acc)),
                )
            )
    edges.sort(key=lambda e: (e.src, e.dst))
    return TranslatedAutomaton(
        propositions=tuple(sorted(names.values())),
        num_states=int(aut.num_states()),
        initial=int(aut.get_init_state_number()),
        edges=tuple(edges),
    )


def _cubes(cond: object, names: dict[int, str]) -> tuple[Cube, ...]:
    """Split a BDD into an irredundant sum of products and read each product's literals."""
    cubes = []
    isop = spot.minato_isop(cond)
    while True:
        cube = isop.next()
        if cube == buddy.bddfalse:
            break
        literals = []
        node = cube
        while node != buddy.bddtrue:
            var = buddy.bdd_var(node)
            high = buddy.bdd_high(node)
            positive = high != buddy.bddfalse
            literals.append((names[var], positive))
            node = high if positive else buddy.bdd_low(node)
        cubes.append(tuple(sorted(literals)))
    return tuple(sorted(cubes))


def _guard_text(text: str) -> str:
    # For display only: Spot quotes names such as "W" (an operator letter); the cubes are exact.
    return {"1": "true", "0": "false"}.get(text, text).replace('"', "")
