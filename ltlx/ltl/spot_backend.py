"""The one module of ltlx that imports Spot.

Everything Spot returns is converted here into plain frozen data — formula trees
(`ltlx.ltl.formula.Formula`), cubes of literals, integers — so that no BDD, `bdd_dict` or SWIG
object escapes. Gotchas handled here: Spot's `'deterministic'` is only
a preference, so determinism is checked on the result; acceptance marks are read per edge and
never interpreted as "the task is done" (that is derived semantically in `ltlx.automaton`).
Infinite-horizon formulas (`translate_omega`) are translated with state-based acceptance
('sbacc': the `'BA'` option alone does not force it), and a state counts as accepting only where
its mark lies in an accepting, non-trivial SCC of `spot.scc_info` (marks also sit on transient
states).
"""

from __future__ import annotations

import atexit
import functools
import os
import re
import resource
import select
import signal
from dataclasses import dataclass

import spot
from spot import buddy

from ltlx.ltl.formula import Formula, ap, op, propositions, rename, to_spot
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


class FormulaTooLargeError(UnsupportedFormulaError):
    """The formula is longer or nests deeper than ltlx walks (MAX_FORMULA_LENGTH, MAX_FORMULA_DEPTH)."""


class TranslationBudgetError(ValueError):
    """Translating the formula broke its TranslationBudget (time, memory or automaton states)."""


MAX_FORMULA_LENGTH = 4_000
"""Characters. The paper's formulas are under 100; Spot's LALR parser runs out of stack near 10k
nested parentheses, and a budget far above any real task keeps every later walk cheap."""
MAX_FORMULA_DEPTH = 100
"""Operator nesting after Spot's parse. Formula trees are walked recursively downstream
(printing, NNF, progression); 100 levels stays far from Python's recursion limit."""


@dataclass(frozen=True, slots=True)
class TranslationBudget:
    """Limits for translating one user-supplied formula in a child process (`check_budget`).

    Spot's translation has no limit of its own and is exponential in the worst case: 14 `F p_i`
    conjuncts need > 3 GB, a 20-proposition nested `F(p0 & F(p1 & ...))` takes 105 s."""

    seconds: float = 10.0
    memory_mb: int = 1_024
    """Address space the translation may add to the process."""
    max_states: int = 5_000
    """Automaton states; a task graph over more is of no use to the explorer."""

    def __post_init__(self) -> None:
        if not (self.seconds > 0 and self.seconds < float("inf")):
            raise ValueError(f"time budget must be a positive number of seconds, got {self.seconds}")
        if self.memory_mb < 64 or self.max_states < 1:
            raise ValueError("memory budget must be >= 64 MB and the state budget >= 1")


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


@dataclass(frozen=True, slots=True)
class OmegaTranslation:
    """A state-based Büchi automaton for an infinite-horizon formula, as plain data.

    Complete, possibly nondeterministic: `semi_deterministic` says whether every state reachable
    from an accepting SCC is deterministic (what `ltlx.automaton.ldba` needs)."""

    propositions: tuple[str, ...]
    num_states: int
    initial: int
    edges: tuple[Edge, ...]
    """Sorted by (src, dst); labels split into cubes. A nondeterministic state has overlapping labels."""
    accepting: tuple[bool, ...]
    """Per state: it carries the Büchi mark *and* lies in an accepting, non-trivial SCC (scc_info),
    i.e. it is on an accepting cycle; marked transient states are not accepting."""
    deterministic: bool
    semi_deterministic: bool


_ERROR_BLOCK = re.compile(r">>> (?P<text>.*)\n(?P<caret>\s*\^+)\n(?P<reason>.*)")


def parse(text: str) -> ParsedFormula:
    """Parse LTL in Spot syntax; raise FormulaSyntaxError with the position of the first error."""
    return _parse(text)[0]


def parse_tree(text: str) -> Formula:
    """Parse LTL in Spot syntax into ltlx's own formula tree (same errors as `parse`)."""
    return _to_tree(_parse(text)[1])


# Spot's lexer loses track of the error location when `[]` (its alias of G) follows F, G or X inside
# "trailing garbage" (`a b F [] 1`): the caret it then prints can be gigabytes long. `G ` is the
# same operator with the same width, so columns in Spot's messages still match the user's text.
# (`[]->` and `[]=>`, PSL's suffix implications, are not G and are left alone.)
_BOX = re.compile(r'"(?:[^"\\]|\\.)*"?|\[\](?![-=]>)')  # `{r}[]-> f` is PSL, left to Spot


def _spot_syntax(text: str) -> str:
    return _BOX.sub(lambda m: "G " if m.group() == "[]" else m.group(), text)


def _parse(text: str) -> tuple[ParsedFormula, spot.formula]:
    if not text.strip():
        raise FormulaSyntaxError(text, 0, 1, "empty formula")
    if len(text) > MAX_FORMULA_LENGTH:
        raise FormulaTooLargeError(f"formula of {len(text):,} characters; ltlx accepts at most {MAX_FORMULA_LENGTH:,}")
    if "\0" in text:
        raise FormulaSyntaxError(text, text.index("\0"), 1, "NUL character")
    try:
        f = spot.formula(_spot_syntax(text))
    except SyntaxError as err:
        match = _ERROR_BLOCK.search(str(err))
        if match is None:
            raise FormulaSyntaxError(text, 0, 1, str(err).strip().splitlines()[-1]) from None
        caret = match["caret"]
        column = min(max(len(caret) - len(caret.lstrip()) - len(">>> "), 0), len(text))
        length = min(len(caret.strip()), max(len(text) - column, 1))
        raise FormulaSyntaxError(text, column, length, match["reason"].strip()) from None
    if not f.is_ltl_formula():
        raise UnsupportedFormulaError(f"{text!r} uses PSL/SERE operators; ltlx accepts LTL only")
    _check_shape(f)
    _check_readable(text, f)
    parsed = ParsedFormula(
        text=text,
        normalized=str(f),
        propositions=tuple(sorted(p.ap_name() for p in spot.atomic_prop_collect(f))),
        syntactic_guarantee=bool(f.is_syntactic_guarantee()),
    )
    return parsed, f


def _check_readable(text: str, f: spot.formula) -> None:
    """Every later step re-reads Spot's printing of the formula, and Spot prints a proposition
    named xor unquoted, which it then cannot read (its parser even makes one up when it recovers
    from `& a xor`); such text is a syntax error here. Spot quotes every other name that looks
    like an operator, so only printings that contain xor are read back (a second parse per
    compile would cost the explorer's thousands of hypotheses)."""
    printed = str(f)
    if "xor" not in printed:
        return
    try:
        spot.formula(printed)
    except SyntaxError:
        raise FormulaSyntaxError(text, 0, max(len(text), 1), f"not a formula (Spot reads it as {printed!r}, which it cannot read back)") from None


def manna_pnueli_class(text: str) -> str:
    """Spot's semantic class, e.g. "guarantee", "safety", "guarantee safety", "recurrence".

    Costly (Spot builds automata to decide it), so callers ask only when the cheap syntactic
    check is inconclusive.
    """
    return str(spot.mp_class(spot.formula(text), "v"))


def _check_shape(f: spot.formula) -> None:
    """Refuse empty proposition names and nesting beyond MAX_FORMULA_DEPTH, without recursion."""
    stack = [(f, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_FORMULA_DEPTH:
            raise FormulaTooLargeError(f"formula nests deeper than {MAX_FORMULA_DEPTH} operators")
        if node.kindstr() == "ap" and not node.ap_name():
            raise UnsupportedFormulaError('empty proposition name ""')
        stack.extend((child, depth + 1) for child in node)


def _to_tree(f: spot.formula) -> Formula:
    """Convert bottom-up with an explicit stack, so no formula depth can exhaust Python's."""
    done: list[Formula] = []
    stack: list[tuple[spot.formula, bool]] = [(f, False)]
    while stack:
        node, children_done = stack.pop()
        kind = node.kindstr()
        if kind == "ap":
            done.append(ap(node.ap_name()))
        elif kind in ("tt", "ff"):
            done.append(Formula(kind))
        elif kind not in _KIND_MAP:
            raise UnsupportedFormulaError(f"operator {kind!r} in {node} is not supported by ltlx")
        elif children_done:
            arity = node.size()
            args = done[len(done) - arity:]
            del done[len(done) - arity:]
            done.append(op(_KIND_MAP[kind], *args))
        else:
            stack.append((node, True))
            stack.extend((child, False) for child in reversed(list(node)))
    return done[0]


def check_budget(text: str, budget: TranslationBudget = TranslationBudget()) -> int:
    """Parse, classify and translate `text` in a child process held to `budget`; return its states.

    Spot runs C++ that no Python signal can interrupt, and a failed allocation inside it aborts the
    process; a child can be killed at the deadline and capped with RLIMIT_AS without harm to the
    caller. One child serves a whole batch (`_BudgetWorker`): forking per formula cost about 18 ms,
    many times the translation of a typical formula. Only user-supplied formulas (the CLI, task
    suites) come through here; the explorer's own hypotheses are small by construction. Raises
    TranslationBudgetError, or the parse errors of `parse`.
    """
    _parse(text)  # syntax and shape errors are the caller's, raised here in-process
    worker = _WORKERS.get(budget)
    if worker is None:
        worker = _WORKERS[budget] = _BudgetWorker(budget)
    states = worker.states(text)
    if states > budget.max_states:
        raise TranslationBudgetError(f"{text!r} translates to {states:,} automaton states; the budget is {budget.max_states:,}")
    return states


class _BudgetWorker:
    """A forked child that translates formulas one at a time under RLIMIT_AS; the parent waits for
    each with the time budget and kills (and later replaces) a child that overruns or dies."""

    _MEMORY = -1

    def __init__(self, budget: TranslationBudget) -> None:
        self.budget = budget
        self.pid: int | None = None
        self.to_child = self.from_child = -1

    def _start(self) -> None:
        down_r, down_w = os.pipe()
        up_r, up_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child; coverage cannot follow it
            try:
                os.close(down_w)
                os.close(up_r)
                _, hard = resource.getrlimit(resource.RLIMIT_AS)
                limit = _address_space() + self.budget.memory_mb * 2**20
                resource.setrlimit(resource.RLIMIT_AS, (limit if hard == resource.RLIM_INFINITY else min(limit, hard), hard))
                _serve(down_r, up_w)
            finally:
                os._exit(0)
        os.close(down_r)
        os.close(up_w)
        self.pid, self.to_child, self.from_child = pid, down_w, up_r

    def _stop(self) -> None:
        if self.pid is None:
            return
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(self.pid, 0)
        os.close(self.to_child)
        os.close(self.from_child)
        self.pid = None

    def states(self, text: str) -> int:
        if self.pid is None:
            self._start()
        data = text.encode()
        try:
            os.write(self.to_child, len(data).to_bytes(4, "little") + data)
        except BrokenPipeError:
            self._stop()
            raise TranslationBudgetError(f"translating {text!r} needed more than the {self.budget.memory_mb:,} MB memory budget") from None
        ready, _, _ = select.select([self.from_child], [], [], self.budget.seconds)
        if not ready:
            self._stop()
            raise TranslationBudgetError(f"translating {text!r} took longer than the {self.budget.seconds:g} s budget")
        reply = _read_exactly(self.from_child, 8)
        value = int.from_bytes(reply, "little", signed=True) if len(reply) == 8 else self._MEMORY
        if value == self._MEMORY:
            self._stop()  # a child that ran out of memory is not trusted with the next formula
            raise TranslationBudgetError(f"translating {text!r} needed more than the {self.budget.memory_mb:,} MB memory budget")
        return value


def _serve(down: int, up: int) -> None:  # pragma: no cover - runs in the budget child
    """The budget child's loop: length-prefixed formula texts in, state counts (or -1) out."""
    while True:
        header = _read_exactly(down, 4)
        if len(header) < 4:
            return
        text = _read_exactly(down, int.from_bytes(header, "little")).decode()
        try:
            f = _parse(text)[1]
            guarantee = bool(f.is_syntactic_guarantee()) or "guarantee" in str(spot.mp_class(f, "v")).split()
            states = int((_translator() if guarantee else _omega_translator()).run(f).num_states())
        except MemoryError:
            states = _BudgetWorker._MEMORY
        os.write(up, states.to_bytes(8, "little", signed=True))


def _read_exactly(fd: int, n: int) -> bytes:
    chunks, got = [], 0
    while got < n:
        chunk = os.read(fd, n - got)
        if not chunk:
            break
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


_WORKERS: dict[TranslationBudget, _BudgetWorker] = {}
"""One budget child per budget in use, started on the first formula that needs it."""


@atexit.register
def _stop_workers() -> None:
    for worker in _WORKERS.values():
        worker._stop()


def _address_space() -> int:
    with open("/proc/self/statm", encoding="ascii") as fh:
        return int(fh.read().split()[0]) * resource.getpagesize()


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


def translate_omega(text: str) -> OmegaTranslation:
    """Translate a formula into a complete, state-based Büchi automaton, preferring determinism.

    Spot's options as `spot.translate(f, "Buchi", "deterministic", "sbacc", "complete")`; the
    result may be nondeterministic (FG a has no deterministic Büchi automaton), which
    `ltlx.automaton` turns into a limit-deterministic one where it can.

    Why the detour through `_canonical`: unlike the minimal automata of co-safe formulas, Spot's
    Büchi automaton for `GF a & GF b` has no canonical shape — it waits for a first or for b first,
    depending on the order of the conjuncts in Spot's memory, which follows the order in which the
    process happened to create them, and on the BDD variable order. So the formula is translated
    as a canonically ordered copy over fresh proposition names, by a fresh translator with its own
    BDD dictionary: the same formula gives the same automaton in every process.
    """
    tree, names = _canonical(_to_tree(spot.formula(text)))
    aut = _omega_translator().run(spot.formula(to_spot(tree)))
    if aut.num_sets() != 1 or not aut.prop_state_acc().is_true():
        raise ValueError(f"Spot returned no state-based Büchi automaton for {text!r}")
    plain = _from_hoa(aut.to_str("hoa")) or _from_bdds(aut)
    info = spot.scc_info(aut)
    accepting = tuple(
        bool(aut.state_is_accepting(s)) and bool(info.is_accepting_scc(info.scc_of(s))) and not info.is_trivial(info.scc_of(s))
        for s in range(aut.num_states())
    )
    edges = tuple(Edge(e.src, e.dst, tuple(sorted(tuple(sorted((names[p], v) for p, v in c)) for c in e.cubes))) for e in plain.edges)
    return OmegaTranslation(
        propositions=tuple(sorted(names[p] for p in plain.propositions)),
        num_states=plain.num_states,
        initial=plain.initial,
        edges=edges,
        accepting=accepting,
        deterministic=bool(spot.is_deterministic(aut)),
        semi_deterministic=bool(spot.is_semi_deterministic(aut)),
    )


_FRESH = [0]
_COMMUTATIVE = ("And", "Or", "Xor", "Equiv")


def _canonical(f: Formula) -> tuple[Formula, dict[str, str]]:
    """`f` with the operands of commutative operators sorted by their printing and its
    propositions renamed, in sorted order, to names no formula of this process has used; the
    mapping back from the fresh names."""
    _FRESH[0] += 1
    fresh = {p: f"ltlx{_FRESH[0]}_{k}" for k, p in enumerate(propositions(f))}

    def order(node: Formula) -> Formula:
        if not node.args:
            return node
        args = tuple(order(a) for a in node.args)
        if node.kind in _COMMUTATIVE:
            args = tuple(sorted(args, key=to_spot))
        return Formula(node.kind, args, node.name)

    return rename(order(f), fresh), {v: k for k, v in fresh.items()}


def _omega_translator() -> spot.translator:
    """A fresh translator of `translate_omega` ('Buchi', 'deterministic', 'sbacc', 'complete', level
    high) with a fresh BDD dictionary: neither carries state from one translation to the next."""
    translator = spot.translator(spot.make_bdd_dict())
    translator.set_type(spot.postprocessor.Buchi)
    translator.set_pref(spot.postprocessor.Deterministic | spot.postprocessor.Complete | spot.postprocessor.SBAcc)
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

