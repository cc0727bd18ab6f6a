"""Fuzz ltlx's CLI with bad input: each input runs `ltlx` in a child capped at 2 GB and 60 s.

The corpus is generated differently from tests/fuzz: formulas by grammar-based mutation of valid
random formulas (token insertion, deletion, duplication, splicing), registry files by byte- and
line-level mutation of a valid experiment, and settings by random `--set`/`--seed`/`--device`
values, all from one seeded RNG. The run-file categories start from real files of tiny training
runs (`ltlx train toy --steps 400`, and the toy-gcrl / toy-ltl2action baselines): `checkpoint`
and `policy` damage checkpoint.pt, policy.pt or gcrl.json of a copy of a run folder (cut at a
random point, random bytes overwritten, a zeroed block as a crash leaves, bytes inserted, another
file of the run in its place) and run `train --resume`, `eval --run` or `inspect` on it; `csv`
mutates the run's eval/toy.csv (a cell replaced by an out-of-range or non-numeric token, cells
dropped, lines doubled, bytes flipped, re-encoded) and reads it with `plot`, `eval --compare` or
`eval --out` (appending). Prints per category: inputs, clean errors (exit 2, one `error:` line),
accepted (exit 0), tracebacks, internal errors (exit 1), hangs, changed (a refused input whose
files were modified anyway), and the peak memory of the slowest children.

    .venv/bin/python benchmarks/fuzz.py --seed 7 --per-category 120 --jobs 2
    .venv/bin/python benchmarks/fuzz.py --only checkpoint,policy,csv --per-category 40
"""

from __future__ import annotations

import argparse
import concurrent.futures
import os
import random
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

CAP_BYTES = 2 * 2**30
TIMEOUT_S = 60
# The child reports its peak resident memory, its own or that of the translation child it forked.
CODE = (
    "import sys, resource\nfrom ltlx.cli.app import main\nrc = 1\ntry:\n    rc = main(sys.argv[1:])\nfinally:\n"
    "    sys.stderr.write('\\nMAXRSS %d\\n' % max(resource.getrusage(w).ru_maxrss for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)))\n"
    "sys.exit(rc)"
)

OPS_UNARY = ["!", "X ", "F ", "G ", "[]", "<>"]
OPS_BINARY = [" & ", " | ", " U ", " R ", " W ", " M ", " -> ", " <-> ", " xor "]
NOISE = ["(", ")", "[", "]", "{", "}", ";", "*", "[*]", "[]", "G[1..3]", "F[2]", "X[!]", '"', '""', "$", "[red]", "\\", "^", "@", "#", "\t", "é", "\u202e"]


def random_formula(rng: random.Random, depth: int) -> str:
    if depth == 0 or rng.random() < 0.25:
        return rng.choice(["a", "b", "c", "p0", "p1", "J", '"W"', "true", "false"])
    if rng.random() < 0.4:
        return rng.choice(OPS_UNARY) + "(" + random_formula(rng, depth - 1) + ")"
    return "(" + random_formula(rng, depth - 1) + rng.choice(OPS_BINARY) + random_formula(rng, depth - 1) + ")"


def mutate_formula(rng: random.Random) -> str:
    tokens = list(random_formula(rng, rng.randint(1, 6)).replace("(", " ( ").replace(")", " ) ").split())
    for _ in range(rng.randint(1, 4)):
        move = rng.random()
        i = rng.randrange(len(tokens) + 1)
        if move < 0.35:
            tokens.insert(i, rng.choice(NOISE + OPS_BINARY + OPS_UNARY))
        elif move < 0.55 and tokens:
            del tokens[min(i, len(tokens) - 1)]
        elif move < 0.75:
            tokens[i:i] = tokens[: rng.randint(1, max(1, len(tokens)))]
        else:
            tokens = tokens[:i] + random_formula(rng, 3).split() + tokens[i:]
    text = " ".join(tokens)
    if rng.random() < 0.1:  # size and depth stress
        text = rng.choice(["X ", "F(", "!("]) * rng.randint(100, 600) + text
    if rng.random() < 0.05:
        text = " & ".join(f"F p{i}" for i in range(rng.randint(12, 16)))
    if rng.random() < 0.05:
        props = [f"p{i}" for i in range(rng.randint(18, 30))]
        text = "".join(f"F({p} & " for p in props[:-1]) + f"F {props[-1]}" + ")" * (len(props) - 1)
    return text


VALID = """experiments:
  fz:
    description: fuzz
    env: {name: toy}
    total_steps: 100
    seed: 3
    agent: {updates_per_step: 0.25, dqn: {hidden: [32, 32]}}
    task_graph: {templates: [sequence-2]}
suites:
  s:
    description: x
    env: toy
    gamma: 0.9
    tasks: [{name: t, formula: F a, layout_seed: 1}]
"""


def mutate_yaml(rng: random.Random) -> bytes:
    lines = VALID.splitlines(keepends=True)
    for _ in range(rng.randint(1, 3)):
        move = rng.random()
        i = rng.randrange(len(lines))
        if move < 0.25:
            lines.insert(i, lines[rng.randrange(len(lines))])  # duplicate keys
        elif move < 0.45:
            lines[i] = lines[i].replace(": ", rng.choice([": .nan ", ": .inf ", ": -1 ", ": [] ", ": &x ", ": *x ", ": {", ": '[/b]' "]), 1)
        elif move < 0.6:
            del lines[i]
        elif move < 0.7:
            lines.insert(i, "bomb: &b0 [x, x, x, x, x, x, x, x]\n" + "".join(f"b{k}: &b{k} [{', '.join([f'*b{k - 1}'] * 8)}]\n" for k in range(1, 8)))
        else:
            lines[i] = lines[i].replace("fz", rng.choice(["../x", "1", "on", "a b", "x/y", ".hidden"]), 1)
    data = "".join(lines).encode()
    if rng.random() < 0.15:
        data = data.replace(b"fuzz", bytes([rng.randrange(128, 256)]) * 2)
    if rng.random() < 0.05:
        data = "".join(lines).encode("utf-16")
    return data


def setting(rng: random.Random) -> list[str]:
    key = rng.choice(["seed", "agent.updates_per_step", "eval_suite", "env.name", "device", "agent.dqn.hidden", "env.num_envs", "task_graph.templates", "nosuch.key"])
    value = rng.choice(["-1", str(2**70), ".nan", ".inf", "[]", "[0]", "nosuch", "zones", "cuda:abc", "cuda", "'[/bold]'", "{", "0", "1e999"])
    return ["experiments", "toy", "--set", f"{key}={value}"]


def out_path(rng: random.Random, tmp: Path) -> list[str]:
    (tmp / "plain").write_text("x")
    (tmp / "folder.png").mkdir(exist_ok=True)
    target = rng.choice(["/proc/x.json", "/proc/self/y/z.dot", str(tmp / "folder.png"), str(tmp / "plain" / "a.svg"), "/sys/a.pdf", "/", str(tmp / "ok.dot")])
    return ["compile", "F a & F b", "--out", target]


# ---- run files and eval CSVs ----------------------------------------------------------------------

# method -> (experiment, steps, eval suite)
RUNS = {"ltlx": ("toy", 400, "toy"), "gcrl-ltl": ("toy-gcrl", 300, "toy-continuous"), "ltl2action": ("toy-ltl2action", 300, "toy")}
CSV_TOKENS = ["", "nan", "NaN", "inf", "-inf", "1e999", "-1", "2", "-0", "0x1", "1_0", " 1", "1.5", str(2**63), str(2**64), "9" * 30, "é", "\x00", '"', "true"]


def train_base_runs(tmp: Path, env: dict[str, str]) -> dict[str, Path]:
    results = tmp / "base"
    runs = {}
    for method, (experiment, steps, _) in RUNS.items():
        cmd = [sys.executable, "-m", "ltlx.cli.app", "train", experiment, "--steps", str(steps), "--results", str(results)]
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        (runs[method],) = (results / "runs" / experiment).iterdir()
    return runs


def damage_bytes(rng: random.Random, data: bytes, others: list[bytes]) -> bytes:
    """One crash- or corruption-like change to a binary file."""
    move = rng.random()
    if move < 0.3:
        return data[: rng.randrange(len(data))]  # cut at a random point
    out = bytearray(data)
    if move < 0.6:
        for _ in range(rng.randint(1, 16)):
            out[rng.randrange(len(out))] = rng.randrange(256)
    elif move < 0.75:
        start = rng.randrange(len(out))
        out[start : start + rng.choice([512, 4096])] = bytes(min(rng.choice([512, 4096]), len(out) - start))
    elif move < 0.9:
        at = rng.randrange(len(out))
        out[at:at] = rng.randbytes(rng.randint(1, 64))
    else:
        return rng.choice(others)  # another file of the run in its place
    return bytes(out)


def damaged_run(rng: random.Random, runs: dict[str, Path], folder: Path, names: dict[str, tuple[str, ...]]) -> tuple[str, Path, str]:
    """A copy of a random run with one of its `names[method]` files damaged: (method, run, file)."""
    method = rng.choice(sorted(names))
    run = folder / runs[method].name
    shutil.copytree(runs[method], run)
    name = rng.choice(names[method])
    others = [p.read_bytes() for p in sorted(run.iterdir()) if p.is_file() and p.name != name and p.stat().st_size]
    (run / name).write_bytes(damage_bytes(rng, (run / name).read_bytes(), others))
    return method, run, name


def checkpoint_input(rng: random.Random, runs: dict[str, Path], folder: Path) -> list[str]:
    method, run, _ = damaged_run(rng, runs, folder, {m: ("checkpoint.pt",) for m in RUNS})
    if method == "ltlx":  # the explorer's checkpoint is read back only by the run engine
        return ["train", "--resume", str(run)]
    return ["eval", "--tasks", RUNS[method][2], "--run", str(run), "--episodes", "1"]


def policy_input(rng: random.Random, runs: dict[str, Path], folder: Path) -> list[str]:
    method, run, _ = damaged_run(rng, runs, folder, {"ltlx": ("policy.pt",), "gcrl-ltl": ("gcrl.json",)})
    if method == "ltlx" and rng.random() < 0.5:
        return ["inspect", "!c U (a & F b)", "--run", str(run)]
    return ["eval", "--tasks", RUNS[method][2], "--run", str(run), "--episodes", "1"]


def mutate_csv(rng: random.Random, data: bytes) -> bytes:
    lines = data.decode().splitlines(keepends=True)
    for _ in range(rng.randint(1, 3)):
        move = rng.random()
        i = rng.randrange(1, len(lines))
        cells = lines[i].rstrip("\n").split(",")
        if move < 0.55:
            cells[rng.randrange(2, len(cells))] = rng.choice(CSV_TOKENS)
            lines[i] = ",".join(cells) + "\n"
        elif move < 0.65:
            del cells[rng.randrange(len(cells))]
            lines[i] = ",".join(cells) + "\n"
        elif move < 0.75:
            lines.insert(i, lines[rng.randrange(len(lines))])
        else:
            lines[i] = ""
    out = "".join(lines).encode()
    if rng.random() < 0.2:
        flipped = bytearray(out)
        for _ in range(rng.randint(1, 8)):
            flipped[rng.randrange(len(flipped))] = rng.randrange(256)
        out = bytes(flipped)
    if rng.random() < 0.05:
        out = "".join(lines).encode(rng.choice(["utf-16", "utf-32"]))
    if rng.random() < 0.1:
        out = out[: rng.randrange(len(out))]
    return out


def csv_input(rng: random.Random, runs: dict[str, Path], folder: Path) -> list[str]:
    folder.mkdir()
    path = folder / "toy.csv"
    path.write_bytes(mutate_csv(rng, (runs["ltlx"] / "eval" / "toy.csv").read_bytes()))
    return rng.choice([
        ["plot", str(path), "--out", str(folder / "fig.png")],
        ["eval", "--compare", str(path)],
        ["eval", "--tasks", "toy", "--method", "random", "--episodes", "1", "--out", str(path)],
    ])  # fmt: skip


def snapshot(folder: Path | None) -> dict[str, bytes]:
    if folder is None:
        return {}
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def run_one(args: list[str], env: dict[str, str], watch: Path | None = None) -> tuple[str, float, float]:
    """('clean' | 'accepted' | 'traceback' | 'internal' | 'hang' | 'changed' | 'other', seconds, peak MB)."""

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (CAP_BYTES, CAP_BYTES))

    before = snapshot(watch)
    start = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-c", CODE, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=cap, env=env)
    try:
        _, err_bytes = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return "hang", time.monotonic() - start, 0.0
    seconds = time.monotonic() - start
    err = err_bytes.decode(errors="replace")
    rss = [line for line in err.splitlines() if line.startswith("MAXRSS ")]
    peak = int(rss[-1].split()[1]) / 1024 if rss else CAP_BYTES / 2**20  # no report: killed at the cap
    if "Traceback" in err:
        return "traceback", seconds, peak
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    if proc.returncode == 0:
        return "accepted", seconds, peak
    if snapshot(watch) != before:  # refused, yet something already written was modified
        return "changed", seconds, peak
    if proc.returncode == 2 and errors:
        return "clean", seconds, peak
    if proc.returncode == 1 and "internal error" in err:
        return "internal", seconds, peak
    return "other", seconds, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--per-category", type=int, default=120)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", default=",".join(CATEGORIES), help=f"comma-separated categories (default: all of {', '.join(CATEGORIES)})")
    opts = parser.parse_args()
    only = opts.only.split(",")
    if unknown := sorted(set(only) - set(CATEGORIES)):
        parser.error(f"unknown categories {', '.join(unknown)} (known: {', '.join(CATEGORIES)})")
    rng = random.Random(opts.seed)
    tmp = Path(tempfile.mkdtemp(prefix="ltlx-fuzz-"))
    base_env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}
    jobs: list[tuple[str, list[str], dict[str, str], Path | None]] = []
    for i in range(opts.per_category):
        jobs.append(("formula", ["compile", "--format", "json", mutate_formula(rng)], base_env, None))
        folder = tmp / f"reg{i}"
        folder.mkdir()
        (folder / "fuzz.yaml").write_bytes(mutate_yaml(rng))
        jobs.append(("registry", ["experiments"], {**base_env, "LTLX_EXPERIMENTS": str(folder)}, None))
        jobs.append(("setting", setting(rng), base_env, None))
        jobs.append(("out-path", out_path(rng, tmp / f"out{i}") if (tmp / f"out{i}").mkdir() is None else [], base_env, None))
    if set(only) & set(FILE_CATEGORIES):
        runs = train_base_runs(tmp, base_env)
        file_rng = random.Random(f"{opts.seed}-files")  # the other categories' inputs stay as they were
        for i in range(opts.per_category):
            for cat, make in FILE_CATEGORIES.items():
                folder = tmp / f"{cat}{i}"
                jobs.append((cat, make(file_rng, runs, folder), base_env, folder))
    jobs = [job for job in jobs if job[0] in only]
    counts: dict[str, Counter[str]] = {}
    slow: dict[str, list[tuple[float, float, str]]] = {}
    started = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(opts.jobs) as pool:
        futures = {pool.submit(run_one, args, env, watch): (cat, args) for cat, args, env, watch in jobs}
        for fut in concurrent.futures.as_completed(futures):
            cat, args = futures[fut]
            outcome, seconds, peak = fut.result()
            counts.setdefault(cat, Counter())[outcome] += 1
            slow.setdefault(cat, []).append((seconds, peak, " ".join(args)[:70]))
            if outcome in ("traceback", "hang", "other", "internal", "changed"):
                print(f"  {outcome}: {' '.join(args)[:200]!r}", file=sys.stderr)
    print(f"seed {opts.seed}, {len(jobs)} inputs, {time.monotonic() - started:.0f} s wall, cap 2 GB / {TIMEOUT_S} s per input")
    print(f"{'category':10} {'inputs':>6} {'clean':>6} {'accepted':>8} {'traceback':>9} {'internal':>8} {'hang':>5} {'changed':>7} {'other':>5}  slowest (s, peak MB); peak MB")
    for cat, c in counts.items():
        worst = max(slow[cat])
        peak = max(p for _, p, _ in slow[cat])
        print(f"{cat:10} {sum(c.values()):6} {c['clean']:6} {c['accepted']:8} {c['traceback']:9} {c['internal']:8} {c['hang']:5} {c['changed']:7} {c['other']:5}  {worst[0]:.1f} s, {worst[1]:.0f} MB; {peak:.0f} MB")


FILE_CATEGORIES = {"checkpoint": checkpoint_input, "policy": policy_input, "csv": csv_input}
CATEGORIES = ("formula", "registry", "setting", "out-path", *FILE_CATEGORIES)


if __name__ == "__main__":
    main()
