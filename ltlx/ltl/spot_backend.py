"""The one module of ltlx that imports Spot.

Everything Spot returns is converted here into plain frozen data — formula trees
(`ltlx.ltl.formula.Formula`), cubes of literals, integers — so that no BDD, `bdd_dict` or SWIG
object escapes. Gotchas handled here (`../shared/spec/baselines.md` §6.1): `'deterministic'` is only
a preference, so determinism is checked on the result; acceptance marks are read per edge and
never interpreted as "the task is done" (that is derived semantically in `ltlx.automaton`).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import spot
from spot import buddy

from ltlx.ltl.formula import Formula, ap, op
from ltlx.types import Cube, Edge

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
    propositions: tuple[str, ...]
    syntactic_guarantee: bool


@dataclass(frozen=True, slots=True)
class TranslatedAutomaton:
    """A deterministic, complete Büchi automaton with transition-based acceptance, as plain data."""

    propositions: tuple[str, ...]
    num_states: int
    initial: int
    edges: tuple[Edge, ...]
    """Sorted by (src, dst); labels split into cubes (an irredundant sum of products)."""
    buchi: tuple[bool, ...]
    """Per edge: it carries the Büchi acceptance mark."""


_ERROR_BLOCK = re.compile(r">>> (?P<text>.*)\n(?P<caret>\s*\^+)\n(?P<reason>.*)")


def parse(text: str) -> ParsedFormula:
    """Parse LTL in Spot syntax; raise FormulaSyntaxError with the position of the first error."""
    return _parse(text)[0]


def parse_tree(text: str) -> Formula:
    """Parse LTL in Spot syntax into ltlx's own formula tree (same errors as `parse`)."""
    return _to_tree(_parse(text)[1])


def _parse(text: str) -> tuple[ParsedFormula, spot.formula]:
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
    parsed = ParsedFormula(
        text=text,
        normalized=str(f),
        propositions=tuple(sorted(p.ap_name() for p in spot.atomic_prop_collect(f))),
        syntactic_guarantee=bool(f.is_syntactic_guarantee()),
    )
    return parsed, f


def manna_pnueli_class(text: str) -> str:
    """Spot's semantic class, e.g. "guarantee", "safety", "guarantee safety", "recurrence".

    Costly (Spot builds automata to decide it), so callers ask only when the cheap syntactic
    check is inconclusive.
    """
    return str(spot.mp_class(spot.formula(text), "v"))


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
    aut = _translator().run(spot.formula(text))
    if not spot.is_deterministic(aut):
        raise ValueError(f"Spot returned a nondeterministic automaton for {text!r}")
    if aut.num_sets() > 1:
        raise ValueError(f"Spot returned {aut.num_sets()} acceptance sets for {text!r}; expected Büchi")
    # Reading the automaton back through Spot's HOA printer is one C++ call; walking edges and BDDs
    # through the SWIG bindings costs microseconds per attribute and made the conversion slower than
    # the translation itself. The BDD walk remains for labels the HOA reader does not expect.
    return _from_hoa(aut.to_str("hoa")) or _from_bdds(aut)


@functools.cache
def _translator() -> spot.translator:
    """One configured translator, reused: `spot.translate` builds a new translator per call, which
    costs more than translating a small formula. Options as `spot.translate(f, "Buchi",
    "deterministic", "complete")` (optimisation level high). Its BDD variable order drifts with
    history, so Spot's state numbers do too; `ltlx.automaton` renumbers states canonically."""
    translator = spot.translator(spot.make_bdd_dict())
    translator.set_type(spot.postprocessor.Buchi)
    translator.set_pref(spot.postprocessor.Deterministic | spot.postprocessor.Complete)
    translator.set_level(spot.postprocessor.High)
    return translator


def _from_hoa(hoa: str) -> TranslatedAutomaton | None:
    """Parse Spot's HOA output (explicit labels in sum-of-products form); None on any other shape."""
    header, _, body = hoa.partition("--BODY--")
    names: list[str] = []
    num_states = initial = -1
    for line in header.splitlines():
        key, _, value = line.partition(": ")
        if key == "States":
            num_states = int(value)
        elif key == "Start":
            initial = int(value)
        elif key == "AP":
            names = [n.replace('\\"', '"') for n in re.findall(r'"((?:[^"\\]|\\.)*)"', value)]
    if num_states < 0 or initial < 0:
        return None
    edges: list[tuple[Edge, bool]] = []
    ap_names = tuple(names)
    state, state_marked = -1, False
    for line in body.splitlines():
        line = line.strip()
        if not line or line == "--END--":
            continue
        if line.startswith("State:"):
            parts = line.split()
            state, state_marked = int(parts[1]), "{" in line
            continue
        if not line.startswith("["):
            return None
        label, _, rest = line[1:].partition("]")
        target = rest.split()
        cubes = _hoa_label_cubes(label, ap_names)
        if cubes is None or not target:
            return None
        edges.append((Edge(state, int(target[0]), cubes), state_marked or "{" in rest))
    return _assemble(names, num_states, initial, edges)


def _assemble(names: list[str] | dict[int, str], num_states: int, initial: int, edges: list[tuple[Edge, bool]]) -> TranslatedAutomaton:
    edges.sort(key=lambda pair: (pair[0].src, pair[0].dst))
    props = names.values() if isinstance(names, dict) else names
    return TranslatedAutomaton(
        propositions=tuple(sorted(set(props))),
        num_states=num_states,
        initial=initial,
        edges=tuple(e for e, _ in edges),
        buchi=tuple(b for _, b in edges),
    )


@functools.lru_cache(maxsize=65536)
def _hoa_label_cubes(label: str, names: tuple[str, ...]) -> tuple[Cube, ...] | None:
    """Cubes of one HOA label such as "0&!1 | 2" (memoised: labels recur across hypotheses)."""
    if label == "t":
        return ((),)
    if label == "f":
        return ()
    cubes = []
    for product in label.split(" | "):
        literals = []
        for lit in product.split("&"):
            negated = lit.startswith("!")
            index = lit[1:] if negated else lit
            if not index.isdigit():
                return None
            literals.append((names[int(index)], not negated))
        cubes.append(tuple(sorted(literals)))
    return tuple(sorted(cubes))


def _from_bdds(aut: object) -> TranslatedAutomaton:
    """The exact, slower route: walk every edge and split its BDD with minato_isop."""
    bdict = aut.get_dict()
    names = {bdict.varnum(a): a.ap_name() for a in aut.ap()}
    accepting_marks = aut.acc()
    edges = []
    for s in range(aut.num_states()):
        for e in aut.out(s):
            cubes = _cubes(e.cond, names)
            edges.append((Edge(int(e.src), int(e.dst), cubes), bool(accepting_marks.accepting(e.acc))))
    return _assemble(names, int(aut.num_states()), int(aut.get_init_state_number()), edges)


def translate_only(text: str) -> int:
    """Spot's translation alone, with the options `translate` uses; returns the state count.

    The baseline of `benchmarks/compile.py`: ltlx's overhead is measured against this.
    """
    return int(spot.translate(spot.formula(text), "Buchi", "deterministic", "complete").num_states())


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

