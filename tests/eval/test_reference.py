"""Published numbers as data: the CSV matches the spec's table and names real suite tasks."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.eval.reference import PUBLISHED_COLUMNS, load_published, published_for_suite

SPEC = Path(__file__).resolve().parents[3] / "shared" / "spec" / "baselines.md"


def test_published_csv_schema_and_suite_tasks() -> None:
    df = load_published()
    assert tuple(df.columns) == PUBLISHED_COLUMNS and len(df) == 42
    assert set(df["method"]) == {"DeepLTL", "GCRL-LTL", "LTL2Action"} and set(df["env"]) == {"zones-deepltl"}
    assert df["source"].str.contains("deep-ltl@3157200").all()
    suite = load_registry(Path(__file__).resolve().parents[2] / "experiments" / "suites").suite("deepltl-finite")
    named = {t for t in df["suite_task"] if t}
    assert named == {t.name for t in suite.tasks}
    summary = published_for_suite(df, [t.name for t in suite.tasks]).set_index("method")
    assert summary.loc["DeepLTL", "tasks"] == 6
    assert summary.loc["DeepLTL", "success_rate"] == pytest.approx((0.922 + 0.912 + 0.962 + 0.901 + 0.912 + 0.978) / 6)
    assert published_for_suite(df, ["avoid-000"]).empty


@pytest.mark.skipif(not SPEC.is_file(), reason="the shared spec is not beside this checkout")
def test_published_numbers_equal_the_spec_table() -> None:
    text = SPEC.read_text()
    section = text[text.index("**ZoneEnv (PointLtl2-v0), finite-horizon**") :]
    section = section[: section.index("**LetterWorld")]
    df = load_published()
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
