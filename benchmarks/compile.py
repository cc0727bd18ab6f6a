"""Full compile (parse + Spot + automaton analysis + task graph) against Spot's translate alone.

Formulas: the B.1 templates (and the chained-until family), the ZoneEnv avoidance formulas
`!a U b` and `!a U (b & (!c U d))` over every assignment of distinct {J, W, R, Y}, and 200 random
co-safe formulas (seeded). For each formula: the median of --repeats timings of each step; the
report gives the median over formulas and the ratio full / translate (target <= 2.0), plus the
time of a cached compile (the explorer's repeated hypotheses).

--process times whole processes instead (median of --repeats): `ltlx compile -f FILE --format
jsonl` on --batch formulas (the sets above, random ones topped up to the count) against a bare
Python script that imports Spot and translates the same lines with spot_backend's translator
options, printing one line per formula; target ratio <= 2.5.

    python benchmarks/compile.py [--repeats 5] [--random 200] [--seed 0] [--json out.json]
    python benchmarks/compile.py --process [--batch 300] [--repeats 7]
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import statistics
import sys
import tempfile
import time
from itertools import permutations
from pathlib import Path

from ltlx.ltl.formula import TRUE, Formula, ap, op, to_spot
from ltlx.ltl.spot_backend import translate_only
from ltlx.ltl.templates import TEMPLATES
from ltlx.taskgraph.compile import clear_cache, compile_formula
from startup import ltlx_argv, process_median  # benchmarks/ is sys.path[0] when run as a script

ZONES = ("J", "R", "W", "Y")

BARE_SPOT = """\
import sys

import spot

translator = spot.translator(spot.make_bdd_dict())
translator.set_type(spot.postprocessor.Buchi)
translator.set_pref(spot.postprocessor.Deterministic | spot.postprocessor.Complete)
translator.set_level(spot.postprocessor.High)
with open(sys.argv[1]) as fh:
    for line in fh:
        if line.strip() and not line.lstrip().startswith("#"):
            print(translator.run(spot.formula(line.strip())).num_states())
"""
"""Spot alone, configured as `ltlx.ltl.spot_backend._translator`: the floor for a batch compile."""


def random_co_safe(rng: random.Random, props: tuple[str, ...], size: int) -> Formula:
    """A random formula of the co-safe NNF grammar (literals, &, |, X, F, U, M) with `size` leaves."""
    if size <= 1:
        p = ap(rng.choice(props))
        return rng.choice([p, op("Not", p), p, TRUE if rng.random() < 0.1 else p])
    kind = rng.choice(["And", "Or", "X", "F", "U", "M", "U", "F"])
    if kind in ("X", "F"):
        return op(kind, random_co_safe(rng, props, size - 1))
    left = rng.randint(1, size - 1)
    return op(kind, random_co_safe(rng, props, left), random_co_safe(rng, props, size - left))


def formula_sets(n_random: int, seed: int) -> dict[str, list[str]]:
    generic = ("a", "b", "c", "d", "e")
    templates = [t.fill(list(generic[: t.arity])) for t in TEMPLATES.values()]
    avoidance = [to_spot(op("U", op("Not", ap(a)), ap(b))) for a, b in permutations(ZONES, 2)]
    avoidance += [
        to_spot(op("U", op("Not", ap(a)), op("And", ap(b), op("U", op("Not", ap(c)), ap(d)))))
        for a, b, c, d in permutations(ZONES, 4)
    ]
    rng = random.Random(seed)
    randoms = [to_spot(random_co_safe(rng, ("a", "b", "c", "d"), rng.randint(2, 8))) for _ in range(n_random)]
    return {"templates": templates, "avoidance": avoidance, "random": randoms}


def timed(fn, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def measure(texts: list[str], repeats: int) -> dict[str, float]:
    spot_t, full_t, cached_t = [], [], []
    for text in texts:
        spot_t.append(timed(lambda: translate_only(text), repeats))
        full_t.append(timed(lambda: compile_formula(text, use_cache=False), repeats))
        clear_cache()
        compile_formula(text)  # warm the cache once, then time hits
        cached_t.append(timed(lambda: compile_formula(text), repeats))
    med_spot, med_full = statistics.median(spot_t), statistics.median(full_t)
    return {
        "formulas": len(texts),
        "translate_ms": 1e3 * med_spot,
        "full_compile_ms": 1e3 * med_full,
        "ratio": med_full / med_spot,
        "cached_compile_ms": 1e3 * statistics.median(cached_t),
    }


def measure_processes(batch: int, seed: int, repeats: int) -> dict[str, float]:
    """Whole-process seconds of `ltlx compile -f` and of the bare Spot script on the same `batch` formulas."""
    fixed = formula_sets(0, seed)
    n_fixed = sum(len(group) for group in fixed.values())
    texts = [t for group in formula_sets(max(batch - n_fixed, 0), seed).values() for t in group][:batch]
    with tempfile.TemporaryDirectory() as tmp:
        formulas, bare = Path(tmp) / "formulas.txt", Path(tmp) / "bare_spot.py"
        formulas.write_text("\n".join(texts) + "\n")
        bare.write_text(BARE_SPOT)
        ltlx_wall, ltlx_cpu = process_median([*ltlx_argv(), "compile", "-f", str(formulas), "--format", "jsonl"], repeats)
        spot_wall, spot_cpu = process_median([sys.executable, str(bare), str(formulas)], repeats)
    return {
        "formulas": len(texts),
        "ltlx_wall_s": ltlx_wall, "bare_spot_wall_s": spot_wall, "ratio_wall": ltlx_wall / spot_wall,
        "ltlx_cpu_s": ltlx_cpu, "bare_spot_cpu_s": spot_cpu, "ratio_cpu": ltlx_cpu / spot_cpu,
    }  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--random", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None, help="also write the figures to this JSON file")
    parser.add_argument("--process", action="store_true", help="time whole processes on --batch formulas instead")
    parser.add_argument("--batch", type=int, default=300, help="with --process: formulas in the file")
    args = parser.parse_args()
    if args.process:
        r = measure_processes(args.batch, args.seed, args.repeats)
        print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, median of {args.repeats}")
        print(f"{'':<52} {'wall s':>7} {'CPU s':>7}")
        label = f"ltlx compile -f FILE --format jsonl ({r['formulas']} formulas)"
        print(f"{label:<52} {r['ltlx_wall_s']:7.3f} {r['ltlx_cpu_s']:7.3f}")
        print(f"{'bare Spot script, same formulas':<52} {r['bare_spot_wall_s']:7.3f} {r['bare_spot_cpu_s']:7.3f}")
        print(f"{'ratio':<52} {r['ratio_wall']:7.2f} {r['ratio_cpu']:7.2f}")
        if args.json:
            Path(args.json).write_text(json.dumps(r, indent=2) + "\n")
        return
    sets = formula_sets(args.random, args.seed)
    sets["all"] = [t for group in sets.values() for t in group]
    results = {name: measure(texts, args.repeats) for name, texts in sets.items()}
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"{'set':<10} {'n':>4} {'translate ms':>13} {'full ms':>9} {'ratio':>6} {'cached ms':>10}")
    for name, r in results.items():
        print(
            f"{name:<10} {r['formulas']:>4} {r['translate_ms']:>13.3f} {r['full_compile_ms']:>9.3f} "
            f"{r['ratio']:>6.2f} {r['cached_compile_ms']:>10.4f}"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)


if __name__ == "__main__":
    main()
