"""Published numbers as data: the CSV matches the spec's table and names real suite tasks."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.eval.reference import PUBLISHED_COLUMNS, load_published, published_for_suite, published_per_task

# DeepLTL's published ZoneEnv (PointLtl2-v0) finite-horizon table (deep-ltl@3157200,
# results/PointLtl2-v0.csv), as mean ± std over seeds: success rate and mean steps of successes.
PUBLISHED_TABLE = r"""
| `F (green & (!blue U yellow)) & F magenta` | 0.922 ± 0.055 | 303.383 ± 19.431 | 0.852 ± 0.026 | 452.186 ± 15.588 | 0.595 ± 0.198 | 424.067 ± 14.948 |
| `(F blue) & (!blue U (green & F yellow))` | 0.912 ± 0.026 | 299.954 ± 9.472 | 0.847 ± 0.052 | 451.177 ± 4.914 | 0.142 ± 0.180 | 416.778 ± 66.381 |
| `F (blue \| green) & F yellow & F magenta` | 0.962 ± 0.039 | 259.748 ± 8.074 | 0.892 ± 0.039 | 449.697 ± 16.817 | 0.667 ± 0.259 | 414.485 ± 68.521 |
| `!(magenta \| yellow) U (blue & F green)` | 0.901 ± 0.026 | 203.357 ± 14.970 | 0.872 ± 0.024 | 303.127 ± 5.834 | 0.690 ± 0.223 | 331.547 ± 41.405 |
| `!green U ((blue \| magenta) & (!green U yellow))` | 0.912 ± 0.020 | 187.131 ± 10.613 | 0.851 ± 0.023 | 290.726 ± 17.393 | 0.660 ± 0.194 | 293.218 ± 63.942 |
| `((green \| blue) => (!yellow U magenta)) U yellow` | 0.978 ± 0.007 | 106.209 ± 7.882 | 0.894 ± 0.012 | 137.417 ± 8.300 | 0.930 ± 0.070 | 123.889 ± 7.299 |
| `RA` | 0.932 ± 0.024 | 261.967 ± 11.793 | — | — | — | — |
| `fixedparity` | 0.960 ± 0.033 | 211.066 ± 12.159 | — | — | — | — |
| `(green => F (yellow & (F (magenta & (F blue))))) U ((blue & F magenta) & (!yellow U green))` | 0.943 ± 0.019 | 322.380 ± 24.014 | — | — | — | — |
"""


PUBLISHED = Path(__file__).resolve().parents[2] / "ltlx" / "registry" / "published"
FINITE_CSV = PUBLISHED / "deepltl_zones.csv"
INFINITE_CSV = PUBLISHED / "deepltl_zones_infinite.csv"

# DeepLTL's published infinite-horizon ZoneEnv table (results_infinite/PointLtl2-v0.csv):
# mean accepting visits per episode, DeepLTL and GCRL-LTL, mean ± std over seeds.
PUBLISHED_INFINITE = {
    "GF blue & GF green": ((4.164, 0.611), (3.136, 0.181)),
    "GF blue & GF green & GF yellow & G !magenta": ((1.713, 0.233), (1.308, 0.046)),
    "FG blue": ((562.812, 136.282), (265.529, 94.539)),
    "FG blue & F (yellow & F green)": ((336.814, 69.428), (178.123, 62.884)),
    "FG magenta & G !yellow": ((587.978, 123.631), (406.515, 75.222)),
    "G ((green | yellow) => F blue) & FG (green | magenta)": ((570.372, 138.975), (380.486, 84.744)),
}


def test_every_published_file_is_loaded() -> None:
    df = load_published()
    assert tuple(df.columns) == PUBLISHED_COLUMNS and len(df) == 42 + 12
    assert set(df["metric"]) == {"success_rate", "mean_steps_success", "accepting_visits"}


def test_published_infinite_csv_equals_the_published_table_and_names_suite_tasks() -> None:
    df = load_published([INFINITE_CSV])
    assert len(df) == 12 and set(df["metric"]) == {"accepting_visits"} and (df["n_seeds"] == 5).all()
    for task, ((dm, ds), (gm, gs)) in PUBLISHED_INFINITE.items():
        for method, mean, std in (("DeepLTL", dm, ds), ("GCRL-LTL", gm, gs)):
            row = df[(df["task"] == task) & (df["method"] == method)]
            assert len(row) == 1 and (row["mean"].iloc[0], row["std"].iloc[0]) == (mean, std), (task, method)
    suite = load_registry(Path(__file__).resolve().parents[2] / "ltlx" / "registry" / "suites").suite("deepltl-infinite")
    assert set(df["suite_task"]) == {t.name for t in suite.tasks}
    per_task = published_per_task(df, [t.name for t in suite.tasks], "accepting_visits")
    assert list(per_task["suite_task"][:2]) == ["deepltl-infinite-1"] * 2 and per_task["mean"].iloc[0] == 4.164
    summary = published_for_suite(df, [t.name for t in suite.tasks]).set_index("method")
    assert summary.loc["GCRL-LTL", "tasks"] == 6 and math.isnan(summary.loc["GCRL-LTL", "success_rate"])


def test_published_csv_schema_and_suite_tasks() -> None:
    df = load_published([FINITE_CSV])
    assert tuple(df.columns) == PUBLISHED_COLUMNS and len(df) == 42
    assert set(df["method"]) == {"DeepLTL", "GCRL-LTL", "LTL2Action"} and set(df["env"]) == {"zones-deepltl"}
    assert df["source"].str.contains("deep-ltl@3157200").all()
    suite = load_registry(Path(__file__).resolve().parents[2] / "ltlx" / "registry" / "suites").suite("deepltl-finite")
    named = {t for t in df["suite_task"] if t}
    assert named == {t.name for t in suite.tasks}
    summary = published_for_suite(df, [t.name for t in suite.tasks]).set_index("method")
    assert summary.loc["DeepLTL", "tasks"] == 6
    assert summary.loc["DeepLTL", "success_rate"] == pytest.approx((0.922 + 0.912 + 0.962 + 0.901 + 0.912 + 0.978) / 6)
    assert published_for_suite(df, ["avoid-000"]).empty


def test_published_numbers_equal_the_published_table() -> None:
    section = PUBLISHED_TABLE
    df = load_published([FINITE_CSV])
    methods = ["DeepLTL", "GCRL-LTL", "LTL2Action"]
    checked = 0
    for line in section.splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        task = cells[0].strip("`").replace("\\|", "|")
        for k, method in enumerate(methods):
            for metric, cell in (("success_rate", cells[1 + 2 * k]), ("mean_steps_success", cells[2 + 2 * k])):
                m = re.match(r"([\d.]+) ± ([\d.]+)", cell)
                if not m:
                    continue
                row = df[(df["task"] == task) & (df["method"] == method) & (df["metric"] == metric)]
                assert len(row) == 1, (task, method, metric)
                assert (row["mean"].iloc[0], row["std"].iloc[0]) == (float(m.group(1)), float(m.group(2)))
                checked += 1
    assert checked == len(df) == 42
