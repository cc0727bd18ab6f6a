"""The study a sweep runs, as pure data: experiments × seeds × `--set` grids, expanded into trials.

    parse_seeds("0-4")                 -> (0, 1, 2, 3, 4)
    parse_seeds("0,2,5-6")             -> (0, 2, 5, 6)
    parse_axis("agent.batch_size=128,256") -> Axis("agent.batch_size", ("128", "256"))
    expand(SweepGrid(experiments=("zones",), seeds=(0, 1), axes=(axis,)))   -> 4 TrialSpecs

A value is YAML text, as for `ltlx train --set`; its commas split values only outside brackets,
braces and quotes, so `--set agent.sac.hidden=[64,64],[256,256]` is two values and `--set
task_graph.templates=[sequence-1,sequence-2]` is one. An axis with one value is a fixed override of
every trial: it is part of the grid but not of the trial names. Trials with several-valued axes
are the cartesian product of their values, in the order the `--set` options were given.

Trial ids are the names of the trial's log, curve copy and run folder root, so they are
deterministic and filesystem-safe: `EXPERIMENT[_KEY=VALUE...]_seedK`, with a short hash of the
exact values appended where a value had to be rewritten (characters outside letters, digits and
`._-`) or the name would be too long.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from dataclasses import dataclass

from ltlx.config.schema import SEED_LIMIT

MAX_TRIALS = 10_000
"""More trials than this is surely a typo in a range (`0-40000`), not a study."""

MAX_ID_LENGTH = 120
"""Trial ids become file names under deep folders; long grids are cut and hashed."""

RESERVED_KEYS = {"seed": "--seeds", "total_steps": "--steps", "device": "--device"}
"""Keys a sweep sets itself, through the option named here."""

_SAFE = re.compile(r"[^A-Za-z0-9._-]+")


class GridError(ValueError):
    """A seed list or `--set` grid that cannot be read; the message is one line naming it."""


@dataclass(frozen=True, slots=True)
class Axis:
    key: str
    """Dotted config key, as for `ltlx train --set`."""
    values: tuple[str, ...]
    """YAML texts, in the order given."""


@dataclass(frozen=True, slots=True)
class SweepGrid:
    experiments: tuple[str, ...]
    seeds: tuple[int, ...]
    axes: tuple[Axis, ...] = ()
    preset: str | None = None
    steps: int | None = None
    """Env steps of every trial (None: each experiment's own total_steps)."""
    device: str | None = None

    @property
    def varying(self) -> tuple[Axis, ...]:
        """The axes with several values: those that tell trials of one experiment and seed apart."""
        return tuple(a for a in self.axes if len(a.values) > 1)

    @property
    def fixed_overrides(self) -> tuple[str, ...]:
        return tuple(f"{a.key}={a.values[0]}" for a in self.axes if len(a.values) == 1)

    def identity(self) -> dict[str, object]:
        """What makes two sweeps the same study (`steps` excluded: a larger budget extends a sweep)."""
        return {
            "experiments": list(self.experiments),
            "seeds": list(self.seeds),
            "set": {a.key: list(a.values) for a in self.axes},
            "preset": self.preset,
            "device": self.device,
        }


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """One `ltlx train` run of the study."""

    id: str
    experiment: str
    seed: int
    point: tuple[tuple[str, str], ...]
    """(key, value) of each several-valued axis at this trial."""
    overrides: tuple[str, ...]
    """`--set` items of this trial: the fixed overrides, then its grid point."""

    @property
    def arm(self) -> str:
        """The experiment and grid point without the seed: seeds of one arm are replicates."""
        return " ".join([self.experiment, *(f"{k}={v}" for k, v in self.point)])


def parse_seeds(text: str) -> tuple[int, ...]:
    """`0-4`, `0,2,5` or a mix (`0-2,7`): distinct seeds in the order given."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            raise GridError(f"--seeds {text!r}: empty item; expected e.g. 0-4 or 0,2,5")
        bounds = part.split("-")
        if len(bounds) > 2 or not all(b.strip().isdigit() for b in bounds):
            raise GridError(f"--seeds {text!r}: {part!r} is not a seed or a range A-B of seeds (non-negative integers)")
        low, high = int(bounds[0]), int(bounds[-1])
        if high < low:
            raise GridError(f"--seeds {text!r}: range {part!r} runs backwards; write {high}-{low}")
        if high >= SEED_LIMIT:
            raise GridError(f"--seeds {text!r}: seeds must be below 2**32, got {high}")
        if high - low >= MAX_TRIALS:
            raise GridError(f"--seeds {text!r}: {high - low + 1} seeds is more than a sweep runs ({MAX_TRIALS} trials at most)")
        for seed in range(low, high + 1):
            if seed in seeds:
                raise GridError(f"--seeds {text!r}: seed {seed} is listed twice")
            seeds.append(seed)
    return tuple(seeds)


def split_values(text: str) -> list[str]:
    """Split at commas that are outside brackets, braces and quotes (YAML flow collections and
    quoted strings keep theirs)."""
    parts, current, depth, quote = [], [], 0, ""
    for char in text:
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
            if depth < 0:
                raise GridError(f"unbalanced brackets in {text!r}")
        elif char == "," and depth == 0:
            parts.append("".join(current))
            current = []
            continue
        current.append(char)
    if quote or depth != 0:
        raise GridError(f"unbalanced {'quote' if quote else 'brackets'} in {text!r}")
    parts.append("".join(current))
    return [p.strip() for p in parts]


def parse_axis(item: str) -> Axis:
    """`KEY=V1,V2,...` → Axis; a single value is a fixed override."""
    if "=" not in item:
        raise GridError(f"--set {item!r}: expected KEY=VALUE or KEY=V1,V2,... (e.g. agent.batch_size=128,256)")
    key, text = (s.strip() for s in item.split("=", 1))
    if not key or not all(part for part in key.split(".")):
        raise GridError(f"--set {item!r}: the key must be a dotted name such as agent.batch_size")
    if key in RESERVED_KEYS:
        raise GridError(f"--set {item!r}: the sweep sets {key} itself; use {RESERVED_KEYS[key]}")
    try:
        values = split_values(text)
    except GridError as err:
        raise GridError(f"--set {item!r}: {err}") from None
    if any(v == "" for v in values):
        raise GridError(f"--set {item!r}: empty value (write '' or null for an empty or null value)")
    repeated = sorted({v for v in values if values.count(v) > 1})
    if repeated:
        raise GridError(f"--set {item!r}: value {repeated[0]!r} is listed twice")
    return Axis(key, tuple(values))


def parse_axes(items: list[str]) -> tuple[Axis, ...]:
    axes = tuple(parse_axis(item) for item in items)
    keys = [a.key for a in axes]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise GridError(f"--set {twice[0]} is given twice; list its values in one --set {twice[0]}=V1,V2")
    return axes


def trial_id(experiment: str, point: tuple[tuple[str, str], ...], seed: int) -> str:
    """`EXPERIMENT[_KEY=VALUE...]_seedK`, hashed where a value is rewritten or the name too long."""
    parts = [experiment, *(f"{_safe(k)}={_safe(v)}" for k, v in point), f"seed{seed}"]
    name = "_".join(parts)
    lossy = any(_safe(k) != k or _safe(v) != v for k, v in point)
    if not lossy and len(name) <= MAX_ID_LENGTH:
        return name
    digest = hashlib.sha1(json.dumps([experiment, list(point), seed]).encode()).hexdigest()[:8]
    tail = f"_seed{seed}_{digest}"
    return "_".join(parts[:-1])[: MAX_ID_LENGTH - len(tail)] + tail


def _safe(text: str) -> str:
    return _SAFE.sub("-", text).strip("-") or "-"


def expand(grid: SweepGrid) -> list[TrialSpec]:
    """Every trial of the grid: by seed, then experiment, then grid point (the first axis slowest),
    so that every arm's first seed runs before any arm's second."""
    if not grid.experiments:
        raise GridError("name at least one EXPERIMENT (see `ltlx experiments`)")
    twice = sorted({e for e in grid.experiments if grid.experiments.count(e) > 1})
    if twice:
        raise GridError(f"experiment {twice[0]!r} is named twice")
    if not grid.seeds:
        raise GridError("--seeds: name at least one seed")
    varying = grid.varying
    points = list(itertools.product(*[[(a.key, v) for v in a.values] for a in varying]))
    count = len(points) * len(grid.experiments) * len(grid.seeds)
    if count > MAX_TRIALS:
        raise GridError(f"the grid has {count:,} trials, more than a sweep runs ({MAX_TRIALS:,} at most)")
    trials = []
    for seed in grid.seeds:
        for experiment in grid.experiments:
            for point in points:
                overrides = (*grid.fixed_overrides, *(f"{k}={v}" for k, v in point))
                trials.append(TrialSpec(trial_id(experiment, point, seed), experiment, seed, tuple(point), overrides))
    ids = [t.id for t in trials]
    clash = sorted({i for i in ids if ids.count(i) > 1})
    if clash:  # a safety net: a rewritten value's id carries a hash of its exact text
        raise GridError(f"two trials would share the name {clash[0]!r}; make the values differ in letters or digits")
    return trials
