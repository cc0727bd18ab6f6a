"""Generate the infinite-horizon ZoneEnv suites into ltlx/registry/suites/zones_infinite.yaml.

    python3 scripts/make_infinite_suites.py --seed 20261216

Deterministic from --seed (Python's `random.Random`), written atomically like
scripts/make_zone_suites.py, whose helpers (Spot quoting of R and W, the atomic write) it reuses.

- infinite (env zones): the infinite-horizon task families of the peers, two instances each with
  distinct propositions drawn from {J, R, W, Y}: patrols of two and three zones (`GF a & GF b`,
  GCRL-LTL's README and DeepLTL), patrols while avoiding (`GF a & GF b & G !c`,
  `GF a & GF b & GF c & G !d`), reach-and-stay (`FG a`, `FG a & G !b`), stay after a sequence
  (`FG a & F(b & F c)`) and GCRL-LTL's traverse family (`GF(a & XF b) & G !c`).
- deepltl-infinite (env zones-deepltl): DeepLTL's six infinite-horizon test formulas
  (`results_infinite/PointLtl2-v0.csv`), as published; its figures are in
  ltlx/registry/published/deepltl_zones_infinite.csv.

Every episode runs to the env's time limit (1000 steps) and is scored by accepting visits.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_zone_suites import GAMMA, SEED_RANGE, ZONE_PROPS, ap, generator_main, render_suites_yaml  # noqa: E402

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "ltlx" / "registry" / "suites" / "zones_infinite.yaml"

INFINITE_SHAPES = (
    ("patrol2", "GF {a} & GF {b}"),
    ("patrol3", "GF {a} & GF {b} & GF {c}"),
    ("patrol2-avoid", "GF {a} & GF {b} & G !{c}"),
    ("patrol3-avoid", "GF {a} & GF {b} & GF {c} & G !{d}"),
    ("stay", "FG {a}"),
    ("stay-avoid", "FG {a} & G !{b}"),
    ("stay-after", "FG {a} & F({b} & F {c})"),
    ("traverse", "GF({a} & XF {b}) & G !{c}"),
)
INSTANCES = 2

DEEPLTL_INFINITE = (
    "GF blue & GF green",
    "GF blue & GF green & GF yellow & G !magenta",
    "FG blue",
    "FG blue & F(yellow & F green)",
    "FG magenta & G !yellow",
    "G((green | yellow) -> F blue) & FG(green | magenta)",
)


def build_suites(seed: int) -> dict:
    rng = random.Random(seed)
    command = f"python3 scripts/make_infinite_suites.py --seed {seed}"
    infinite: list[dict] = []
    for _ in range(INSTANCES):
        for shape, pattern in INFINITE_SHAPES:
            formula = ""
            while not formula or any(t["formula"] == formula for t in infinite):  # instances differ
                a, b, c, d = (ap(p) for p in rng.sample(ZONE_PROPS, len(ZONE_PROPS)))
                formula = pattern.format(a=a, b=b, c=c, d=d)
            infinite.append({"name": f"inf-{len(infinite):03d}-{shape}", "formula": formula, "layout_seed": rng.randrange(SEED_RANGE)})
    deepltl = [
        {"name": f"deepltl-infinite-{i + 1}", "formula": f, "layout_seed": rng.randrange(SEED_RANGE)} for i, f in enumerate(DEEPLTL_INFINITE)
    ]
    return {
        "infinite": {
            "description": "Infinite-horizon ZoneEnv tasks scored by accepting visits: patrols of 2 and 3 zones, "
            "patrols while avoiding, reach-and-stay, stay after a sequence, GCRL-LTL's traverse; 16 fixed pairs.",
            "env": "zones",
            "gamma": GAMMA,
            "generator": command,
            "tasks": infinite,
        },
        "deepltl-infinite": {
            "description": "DeepLTL's six infinite-horizon test formulas on its ZoneEnv variant (PointLtl2-v0), scored by accepting visits.",
            "env": "zones-deepltl",
            "gamma": GAMMA,
            "generator": command,
            "tasks": deepltl,
        },
    }


def render_yaml(seed: int) -> str:
    return render_suites_yaml(
        build_suites(seed), script="make_infinite_suites.py", seed=seed,
        what="Infinite-horizon ZoneEnv suites (accepting visits within the horizon).",
    )


def main() -> None:
    generator_main(__doc__.splitlines()[0], render_yaml, DEFAULT_OUT, "seed of the proposition and layout-seed draws")


if __name__ == "__main__":
    main()
