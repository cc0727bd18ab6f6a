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


@dataclass(frozen=True, slots=True)
class TranslatedEdge:
    src: int
    dst: int
    guard: str
    """The label as text, cubes joined by |, literals sorted by name: "!j & !r & w & !y"."""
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
    )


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
    f = spot.formula(text)
    aut = spot.translate(f, "Buchi", "deterministic", "complete")
    if not spot.is_deterministic(aut):
        raise ValueError(f"Spot returned a nondeterministic automaton for {text!r}")
    if aut.num_sets() > 1:
        raise ValueError(f"Spot returned {aut.num_sets()} acceptance sets for {text!r}; expected Büchi")
    # Reading the automaton back through Spot's HOA printer is one C++ call; walking edges and BDDs
    # through the SWIG bindings costs microseconds per attribute and made the conversion slower than
    # the translation itself. The BDD walk remains for labels the HOA reader does not expect.
    return _from_hoa(aut.to_str("hoa")) or _from_bdds(aut)


_HOA_LITERAL = re.compile(r"^(!?)(\d+)$")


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
    edges: list[TranslatedEdge] = []
    labels: dict[str, tuple[Cube, ...] | None] = {}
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
        if label not in labels:
            labels[label] = _hoa_label_cubes(label, names)
        cubes = labels[label]
        if cubes is None or not target:
            return None
        marked = state_marked or "{" in rest
        edges.append(TranslatedEdge(state, int(target[0]), _dnf_text(cubes), cubes, marked))
    edges.sort(key=lambda e: (e.src, e.dst))
    return TranslatedAutomaton(tuple(sorted(set(names))), num_states, initial, tuple(edges))


def _hoa_label_cubes(label: str, names: list[str]) -> tuple[Cube, ...] | None:
    if label == "t":
        return ((),)
    if label == "f":
        return ()
    cubes = []
    for product in label.split(" | "):
        literals = []
        for lit in product.split("&"):
            match = _HOA_LITERAL.match(lit.strip())
            if match is None:
                return None
            literals.append((names[int(match[2])], not match[1]))
        cubes.append(tuple(sorted(literals)))
    return tuple(sorted(cubes))


def _dnf_text(cubes: tuple[Cube, ...]) -> str:
    if not cubes:
        return "false"
    texts = [" & ".join(p if v else f"!{p}" for p, v in c) or "true" for c in cubes]
    return texts[0] if len(texts) == 1 else " | ".join(f"({t})" if " & " in t else t for t in texts)


def _from_bdds(aut: object) -> TranslatedAutomaton:
    """The exact, slower route: walk every edge and split its BDD with minato_isop."""
    bdict = aut.get_dict()
    names = {bdict.varnum(a): a.ap_name() for a in aut.ap()}
    accepting_marks = aut.acc()
    edges = []
    for s in range(aut.num_states()):
        for e in aut.out(s):
            cubes = _cubes(e.cond, names)
            edges.append(TranslatedEdge(int(e.src), int(e.dst), _dnf_text(cubes), cubes, bool(accepting_marks.accepting(e.acc))))
    edges.sort(key=lambda e: (e.src, e.dst))
    return TranslatedAutomaton(
        propositions=tuple(sorted(names.values())),
        num_states=int(aut.num_states()),
        initial=int(aut.get_init_state_number()),
        edges=tuple(edges),
    )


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

