"""benchmarks/infinite_families.py: accepting visits per task family against a reference level."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from tests.repo_scripts import load_script

families = load_script("benchmarks/infinite_families.py")


def _rows(method: str, seed: int, visits: dict[str, list[float]], sinks: int = 0) -> pd.DataFrame:
    rows = [{"method": method, "seed": seed, "task": t, "accepting_visits": v, "rejecting_sink": 0} for t, vs in visits.items() for v in vs]
    for row in rows[:sinks]:
        row["rejecting_sink"] = 1
    return pd.DataFrame(rows)


def test_families_pool_their_tasks_and_seeds_and_divide_by_the_reference(tmp_path: Path) -> None:
    assert families.family("inf-008-patrol2") == "patrol2" and families.family("inf-003-patrol3-avoid") == "patrol3-avoid"
    assert families.family("deepltl-infinite-3") == "deepltl-infinite-3"  # one formula, one family
    seed0 = _rows("ltlx", 0, {"inf-000-patrol2": [2.0, 4.0], "inf-008-patrol2": [6.0, 4.0], "inf-003-stay": [100.0]}, sinks=1)
    seed1 = _rows("ltlx", 1, {"inf-000-patrol2": [1.0, 1.0], "inf-008-patrol2": [1.0, 1.0]})
    oracle = _rows("oracle", 0, {"inf-000-patrol2": [5.0], "inf-008-patrol2": [5.0], "inf-003-stay": [400.0]})
    paths = []
    for k, frame in enumerate((seed0, seed1)):
        paths.append(tmp_path / f"s{k}.csv")
        frame.to_csv(paths[-1], index=False)
    (tmp_path / "oracle.csv").write_text(oracle.to_csv(index=False))
    lines = families.table(families.read(paths), families.read([tmp_path / "oracle.csv"])).splitlines()
    rows = {line.split(" | ")[0].strip("| "): line for line in lines[2:]}
    assert set(rows) == {"patrol2", "stay"}
    # patrol2: seed 0 means 4.0, seed 1 1.0, pooled 2.5 over 8 episodes; the oracle's 5.0
    assert "| 5.00 | 2.50 (4.00 / 1.00) | 0.50 | 1 of 8 |" in rows["patrol2"]
    assert "| 400.00 | 100.00 | 0.25 | 0 of 1 |" in rows["stay"]


def test_a_csv_without_infinite_columns_is_a_one_line_error(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "co-safe.csv").write_text("method,seed,task,success\nltlx,0,avoid-000,1\n")
    assert families.main([str(tmp_path / "co-safe.csv"), "--reference", str(tmp_path / "co-safe.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not an infinite-horizon eval CSV" in err
