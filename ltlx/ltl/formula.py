"""A small, immutable LTL formula tree that the rest of ltlx can walk without Spot.

Spot parses (see `spot_backend.parse`); everything downstream — renaming propositions, printing,
formula progression, the hypothesis generators in tests — works on these plain nodes.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

# Operator kinds and their arity. Names follow Spot's `kindstr()` where one exists.
UNARY = ("Not", "X", "F", "G")
BINARY = ("U", "R", "W", "M", "Implies", "Equiv", "Xor")
NARY = ("And", "Or")
_INFIX = {"U": "U", "R": "R", "W": "W", "M": "M", "Implies": "->", "Equiv": "<->", "Xor": "xor"}
_PREFIX = {"Not": "!", "X": "X", "F": "F", "G": "G"}


@dataclass(frozen=True, slots=True)
class Formula:
    """One node: `kind` is "ap", "tt", "ff" or an operator kind; `name` is set for "ap"."""

    kind: str
    args: tuple[Formula, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind == "ap":
            if not self.name or self.args:
                raise ValueError("an atomic proposition has a name and no arguments")
        elif self.kind in ("tt", "ff"):
            if self.args:
                raise ValueError("constants take no arguments")
        elif self.kind in UNARY:
            if len(self.args) != 1:
                raise ValueError(f"{self.kind} takes one argument")
        elif self.kind in BINARY:
            if len(self.args) != 2:
                raise ValueError(f"{self.kind} takes two arguments")
        elif self.kind in NARY:
            if len(self.args) < 2:
                raise ValueError(f"{self.kind} takes at least two arguments")
        else:
            raise ValueError(f"unknown formula kind {self.kind!r}")

    def __str__(self) -> str:
        return to_spot(self)


TRUE = Formula("tt")
FALSE = Formula("ff")


def ap(name: str) -> Formula:
    return Formula("ap", name=name)


def op(kind: str, *args: Formula) -> Formula:
    return Formula(kind, tuple(args))


def propositions(f: Formula) -> tuple[str, ...]:
    """The sorted atomic propositions of `f`."""
    found: set[str] = set()
    stack = [f]
    while stack:
        node = stack.pop()
        if node.kind == "ap":
            found.add(node.name)
        stack.extend(node.args)
    return tuple(sorted(found))


def rename(f: Formula, mapping: Mapping[str, str]) -> Formula:
    """Replace atomic propositions by name; names not in `mapping` stay."""
    if f.kind == "ap":
        return ap(mapping.get(f.name, f.name))
    if not f.args:
        return f
    return Formula(f.kind, tuple(rename(a, mapping) for a in f.args))


# Names Spot would read as operators or constants: upper-case single letters F G X U R W M
# (so ZoneEnv's W and R must be quoted) and the keywords true/false/xor.
_BARE_NAME = re.compile(r"[a-z_][A-Za-z0-9_]*")
_RESERVED = frozenset({"true", "false", "xor", "F", "G", "X", "U", "R", "W", "M"})


def to_spot(f: Formula) -> str:
    """Spot syntax, parenthesised wherever precedence could matter, so Spot reparses it exactly."""
    if f.kind == "ap":
        bare = _BARE_NAME.fullmatch(f.name) and f.name not in _RESERVED
        return f.name if bare else '"' + f.name.replace('"', '\\"') + '"'
    if f.kind == "tt":
        return "true"
    if f.kind == "ff":
        return "false"
    if f.kind in _PREFIX:
        return f"{_PREFIX[f.kind]}{_wrap(f.args[0])}"
    if f.kind in _INFIX:
        return f"{_wrap(f.args[0])} {_INFIX[f.kind]} {_wrap(f.args[1])}"
    joiner = " & " if f.kind == "And" else " | "
    return joiner.join(_wrap(a) for a in f.args)


def _wrap(f: Formula) -> str:
    text = to_spot(f)
    return text if f.kind in ("ap", "tt", "ff") or f.kind in _PREFIX else f"({text})"


def nnf(f: Formula) -> Formula:
    """Negation normal form over {ap, !ap, tt, ff, And, Or, X, U, R, W, M}; F and G are unfolded
    (F a = true U a, G a = false R a) and ->, <->, xor are expanded."""
    return _nnf(f, negate=False)


def _nnf(f: Formula, negate: bool) -> Formula:
    k, a = f.kind, f.args
    if k == "ap":
        return op("Not", f) if negate else f
    if k == "tt":
        return FALSE if negate else TRUE
    if k == "ff":
        return TRUE if negate else FALSE
    if k == "Not":
        return _nnf(a[0], not negate)
    if k in ("And", "Or"):
        flipped = {"And": "Or", "Or": "And"}[k] if negate else k
        return Formula(flipped, tuple(_nnf(x, negate) for x in a))
    if k == "X":
        return op("X", _nnf(a[0], negate))
    if k == "F":
        return _nnf(op("U", TRUE, a[0]), negate)
    if k == "G":
        return _nnf(op("R", FALSE, a[0]), negate)
    if k == "Implies":
        return _nnf(op("Or", op("Not", a[0]), a[1]), negate)
    if k == "Equiv":
        both = op("And", a[0], a[1])
        neither = op("And", op("Not", a[0]), op("Not", a[1]))
        return _nnf(op("Or", both, neither), negate)
    if k == "Xor":
        return _nnf(op("Not", op("Equiv", a[0], a[1])), negate)
    # Dualities: !(a U b) = !a R !b, !(a R b) = !a U !b, !(a W b) = !a M !b, !(a M b) = !a W !b.
    dual = {"U": "R", "R": "U", "W": "M", "M": "W"}
    kind = dual[k] if negate else k
    return Formula(kind, (_nnf(a[0], negate), _nnf(a[1], negate)))
