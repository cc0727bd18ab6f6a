"""Generate the ZoneEnv evaluation suites into ltlx/registry/suites/zones.yaml.

    python3 scripts/make_zone_suites.py --seed 20261213

Deterministic from --seed (Python's `random.Random`, as LTL2Action's samplers use Python's
`random`); the YAML is written to a temporary file and renamed over the target, so a reader never
sees half a file. Suites (spec §6):

- avoidance: LTL2Action's `Until_1_2_1_1` distribution, 50 fixed (formula, layout seed) pairs.
  With probability 1/2 `!a U b`, otherwise `!a U (b & (!c U d))`, propositions distinct, drawn
  from {J, R, W, Y}.
- chain: GCRL-LTL's `F(a & F(b & F(c & F d)))`, one task per permutation of the four colours (24).
- deepltl-finite: DeepLTL's six finite-horizon test formulas, on the DeepLTL variant env.
- generalization: 50 co-safe tasks whose shapes are none of the explorer's training templates
  (`ltlx.ltl.templates`: sequence-1..3, chained-until-2..3 in ltlx/registry/zones.yaml), the eight
  `GENERALIZATION_SHAPES` taken in turn with distinct propositions drawn from {J, R, W, Y}:
  a 3-goal sequence under one avoid set, 4-goal sequences, 3- and 4-goal conjunctions in any
  order, disjunctive reaches and untils, and two avoid sets at once.

The suites draw from one generator in the order listed, so adding a suite at the end leaves the
earlier suites' draws (and their fixed pairs) unchanged.

Formulas are in Spot syntax. Spot reads the capitals F, G, X, U, R, W, M as operators, so the
ZoneEnv propositions R and W are written double-quoted ("R", "W"): `!J U "W"` parses as J, W;
an unquoted `!J U W` is a Spot syntax error.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import itertools
import os
import random
import sys
import tempfile
from pathlib import Path

import yaml

# Run from a bare checkout too: the sampler lives in the package (pure Python, no Spot).
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from ltlx.ltl.formula import Formula  # noqa: E402
from ltlx.ltl.samplers import UntilSampler  # noqa: E402

# The canonical propositions of ltlx.envs.catalog ENVS["zones"] (the catalog is not imported, to
# keep this script's imports minimal); tests/envs/test_zones_suites.py checks they agree.
ZONE_PROPS = ("J", "R", "W", "Y")
SPOT_OPERATOR_LETTERS = frozenset("FGXURWM")
DEFAULT_OUT = Path(__file__).resolve().parent.parent / "ltlx" / "registry" / "suites" / "zones.yaml"
AVOIDANCE_SIZE = 50
GAMMA = 0.998  # ZoneEnv discount of L2A, GCRL and DeepLTL (spec §5.2)
SEED_RANGE = 2**31  # layout seeds are drawn in [0, 2^31)

DEEPLTL_FINITE = (
    "F(green & (!blue U yellow)) & F magenta",
    "F blue & (!blue U (green & F yellow))",
    "F(blue | green) & F yellow & F magenta",
    "!(magenta | yellow) U (blue & F green)",
    "!green U ((blue | magenta) & (!green U yellow))",
    "((green | blue) -> (!yellow U magenta)) U yellow",
)


# (shape, pattern over distinct propositions {a}..{d}); none is a training template: sequence-3 is
# F(a & F(b & F c)) with nothing to avoid, chained-until forbids each later goal only until the
# one before it.
GENERALIZATION_SHAPES = (
    ("seq3-avoid", "!{d} U ({a} & (!{d} U ({b} & (!{d} U {c}))))"),
    ("seq4", "F({a} & F({b} & F({c} & F {d})))"),
    ("conj3", "F {a} & F {b} & F {c}"),
    ("conj4", "F {a} & F {b} & F {c} & F {d}"),
    ("disj-reach", "F({a} | {b}) & F {c}"),
    ("disj-until", "(!{a} U {b}) | (!{c} U {d})"),
    ("avoid2", "(!{a} & !{b}) U {c}"),
    ("avoid2-then", "(!{a} & !{b}) U ({c} & F {d})"),
)
GENERALIZATION_SIZE = 50


def ap(prop: str) -> str:
    """A proposition in Spot syntax: quoted when Spot would read it as an operator."""
    return f'"{prop}"' if prop in SPOT_OPERATOR_LETTERS else prop


UNTIL_1_2_1_1 = UntilSampler(ZONE_PROPS, 1, 2, 1, 1)


def render(f: Formula) -> str:
    """An until chain in the suite's spelling: `!a U b`, `!a U (b & (!c U d))`."""
    if f.kind == "ap":
        return ap(f.name)
    if f.kind == "Not":
        return "!" + render(f.args[0])
    if f.kind == "U":
        return f"{render(f.args[0])} U {_wrap(f.args[1])}"
    if f.kind == "And":
        return " & ".join(_wrap(a) for a in f.args)
    raise ValueError(f"unexpected operator {f.kind} in an until chain")


def _wrap(f: Formula) -> str:
    return render(f) if f.kind in ("ap", "Not") else f"({render(f)})"


def avoidance_formula(rng: random.Random) -> str:
    """One draw of LTL2Action's `Until_1_2_1_1` (`ltlx.ltl.samplers.UntilSampler`): 1 conjunct, 1 or 2 levels."""
    return render(UNTIL_1_2_1_1.sample(rng))


def chain_formula(order: tuple[str, ...]) -> str:
    a, b, c, d = (ap(p) for p in order)
    return f"F({a} & F({b} & F({c} & F {d})))"


def generalization_formula(pattern: str, rng: random.Random) -> str:
    """`pattern` filled with the four propositions in a random order (each used at most once)."""
    a, b, c, d = (ap(p) for p in rng.sample(ZONE_PROPS, len(ZONE_PROPS)))
    return pattern.format(a=a, b=b, c=c, d=d)


def build_suites(seed: int) -> dict:
    """All four suites as the registry's plain data (`suites:` mapping)."""
    rng = random.Random(seed)
    command = f"python3 scripts/make_zone_suites.py --seed {seed}"
    avoidance = [
        {"name": f"avoid-{i:03d}", "formula": avoidance_formula(rng), "layout_seed": rng.randrange(SEED_RANGE)}
        for i in range(AVOIDANCE_SIZE)
    ]
    chain = [
        {"name": f"chain-{i:03d}", "formula": chain_formula(order), "layout_seed": rng.randrange(SEED_RANGE)}
        for i, order in enumerate(itertools.permutations(ZONE_PROPS))
    ]
    deepltl = [
        {"name": f"deepltl-finite-{i + 1}", "formula": f, "layout_seed": rng.randrange(SEED_RANGE)}
        for i, f in enumerate(DEEPLTL_FINITE)
    ]
    generalization = []
    for i in range(GENERALIZATION_SIZE):
        shape, pattern = GENERALIZATION_SHAPES[i % len(GENERALIZATION_SHAPES)]
        formula = generalization_formula(pattern, rng)
        generalization.append({"name": f"gen-{i:03d}-{shape}", "formula": formula, "layout_seed": rng.randrange(SEED_RANGE)})
    return {
        "avoidance": {
            "description": "LTL2Action Until_1_2_1_1 avoidance tasks (!a U b, !a U (b & (!c U d))), 50 fixed pairs.",
            "env": "zones",
            "gamma": GAMMA,
            "generator": command,
            "tasks": avoidance,
        },
        "chain": {
            "description": "GCRL-LTL chain tasks F(a & F(b & F(c & F d))), one per permutation of J, R, W, Y.",
            "env": "zones",
            "gamma": GAMMA,
            "generator": command,
            "tasks": chain,
        },
        "deepltl-finite": {
            "description": "DeepLTL's six finite-horizon test formulas on its ZoneEnv variant (PointLtl2-v0).",
            "env": "zones-deepltl",
            "gamma": GAMMA,
            "generator": command,
            "tasks": deepltl,
        },
        "generalization": {
            "description": "Co-safe shapes outside the training templates: 3/4-goal sequences, conjunctions in any order, "
            "disjunctions, two avoid sets at once; 50 fixed pairs.",
            "env": "zones",
            "gamma": GAMMA,
            "generator": command,
            "tasks": generalization,
        },
    }


def render_suites_yaml(suites: dict[str, object], *, script: str, seed: int, what: str) -> str:
    """The suite file's text: a header naming the command that made it, then the suites."""
    header = (
        f"# Generated by `python3 scripts/{script} --seed {seed}`; do not edit by hand.\n"
        f"# {what} R and W are quoted: Spot reads bare R, W as operators.\n"
    )
    body = yaml.safe_dump({"suites": suites}, sort_keys=False, default_flow_style=None, width=200, allow_unicode=True)
    return header + body


def render_yaml(seed: int) -> str:
    return render_suites_yaml(build_suites(seed), script="make_zone_suites.py", seed=seed, what="ZoneEnv evaluation suites (spec zoneenv.md §6).")


def write_atomically(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; the suite file is ordinary repository data
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def generator_main(description: str, render: Callable[[int], str], default_out: Path, seed_help: str) -> None:
    """The command line of a suite generator: --seed and --out, then an atomic write."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--seed", type=int, required=True, help=seed_help)
    parser.add_argument("--out", type=Path, default=default_out, help="output YAML (default: %(default)s)")
    args = parser.parse_args()
    write_atomically(args.out, render(args.seed))
    print(f"wrote {args.out}")


def main() -> None:
    generator_main(__doc__.splitlines()[0], render_yaml, DEFAULT_OUT, "seed of the formula and layout-seed draws")


if __name__ == "__main__":
    main()
