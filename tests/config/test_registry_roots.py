"""Where registry entries come from: the built-in registry shipped in the package, plus the user's."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.config.registry import BUILTIN_ROOT, load_registry, registry_roots, source_label
from ltlx.config.strict import ConfigError
from ltlx.eval.reference import published_files

USER = """experiments:
  toy:
    description: "my toy"
    method: ltlx
    env: {name: toy}
    total_steps: 123
    eval_suite: toy
  mine:
    description: "new"
    method: ltlx
    env: {name: toy}
    total_steps: 10
"""


def test_builtin_registry_lives_in_the_package_and_loads_from_any_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LTLX_EXPERIMENTS", raising=False)
    monkeypatch.chdir(tmp_path)
    assert BUILTIN_ROOT == Path(__file__).resolve().parents[2] / "ltlx" / "registry"
    assert registry_roots() == [BUILTIN_ROOT]
    reg = load_registry()
    assert {"toy", "zones", "minigrid"} <= set(reg.experiments) and "avoidance" in reg.suites
    assert {source_label(p) for p in reg.sources.values()} == {"built-in"}
    assert [p.name for p in published_files()] == ["deepltl_zones.csv", "deepltl_zones_infinite.csv"]


def test_cwd_experiments_adds_to_and_overrides_builtin_entries(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LTLX_EXPERIMENTS", raising=False)
    (tmp_path / "experiments").mkdir()
    (tmp_path / "experiments" / "mine.yaml").write_text(USER)
    monkeypatch.chdir(tmp_path)
    reg = load_registry()
    assert reg.experiments["toy"].total_steps == 123  # replaced
    assert reg.experiments["mine"].description == "new"  # added
    assert "zones" in reg.experiments  # built-in entries stay
    assert source_label(reg.sources["experiments/toy"]) == str(tmp_path / "experiments" / "mine.yaml")
    assert source_label(reg.sources["experiments/zones"]) == "built-in"
    assert reg.experiment("toy", ["seed=5"]).total_steps == 123  # overrides start from the user's raw entry


def test_env_var_registry_must_exist_and_duplicates_within_one_root_are_errors(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(tmp_path / "missing"))
    with pytest.raises(ConfigError, match="missing does not exist"):
        load_registry()
    root = tmp_path / "reg"
    root.mkdir()
    (root / "a.yaml").write_text(USER)
    (root / "b.yaml").write_text(USER)
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(root))
    with pytest.raises(ConfigError, match=r"b.yaml: experiments.toy is already defined in .*a.yaml"):
        load_registry()


def test_user_published_csv_replaces_the_builtin_one_of_the_same_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "published").mkdir(parents=True)
    (tmp_path / "published" / "deepltl_zones.csv").write_text("x\n")
    (tmp_path / "published" / "extra.csv").write_text("x\n")
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(tmp_path))
    assert published_files() == [
        tmp_path / "published" / "deepltl_zones.csv", BUILTIN_ROOT / "published" / "deepltl_zones_infinite.csv", tmp_path / "published" / "extra.csv",
    ]  # fmt: skip
