"""Bad registry files (LTLX_EXPERIMENTS → a tmp folder) through `ltlx experiments`: one clean error
naming the file (and line where there is one), never a traceback, hang or blow-up."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.fuzz.harness import assert_clean_error, run_cli, run_cli_capped

GOOD_EXPERIMENT = """experiments:
  fz:
    description: fuzz
    env: {name: toy}
    total_steps: 100
"""

BAD_FILES: list[tuple[str, bytes, str]] = [
    ("latin1", "experiments:\n  fz:\n    description: caf\xe9\n".encode("latin-1"), "not UTF-8"),
    ("utf16", GOOD_EXPERIMENT.encode("utf-16"), "not UTF-8"),
    ("duplicate", (GOOD_EXPERIMENT + "    total_steps: 200\n").encode(), "duplicate key 'total_steps'"),
    ("int key", b"experiments:\n  1: {description: x, env: {name: toy}, total_steps: 1}\n  b: {}\n", "is not a string"),
    ("bool key", b"experiments:\n  on: {description: x, env: {name: toy}, total_steps: 1}\n", "is not a string"),
    ("recursive anchor", b"experiments:\n  fz: &a\n    description: x\n    env: {name: toy}\n    total_steps: 1\n    presets: {p: *a}\n", "refers to a node that contains it"),
    ("alias bomb", b"a: &a [x, x, x, x, x, x, x, x, x]\n" + b"".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n".encode() for i in range(8)), "aliases"),
    ("markup description", GOOD_EXPERIMENT.replace("fuzz", "'[/bold] [red'").encode(), None),
    ("nan", (GOOD_EXPERIMENT + "    agent: {updates_per_step: .nan}\n").encode(), "finite number"),
    ("inf", (GOOD_EXPERIMENT + "    agent: {updates_per_step: .inf}\n").encode(), "finite number"),
    ("negative seed", (GOOD_EXPERIMENT + "    seed: -1\n").encode(), "2**32"),
    ("huge seed", (GOOD_EXPERIMENT + f"    seed: {2**70}\n").encode(), "2**32"),
    ("empty hidden", (GOOD_EXPERIMENT + "    agent: {dqn: {hidden: []}}\n").encode(), "hidden"),
    ("zero width", (GOOD_EXPERIMENT + "    agent: {sac: {hidden: [0]}}\n").encode(), "hidden"),
    ("no templates", (GOOD_EXPERIMENT + "    task_graph: {templates: []}\n").encode(), "templates"),
    ("escaping name", GOOD_EXPERIMENT.replace("fz:", "../../escape:").encode(), "a name is"),
    ("bad device", (GOOD_EXPERIMENT + "    device: cuda:abc\n").encode(), "device"),
    ("negative layout seed", b"suites:\n  s:\n    description: x\n    env: toy\n    gamma: 0.9\n    tasks: [{name: t, formula: F a, layout_seed: -3}]\n", "layout_seed"),
    ("unknown suite", (GOOD_EXPERIMENT + "    eval_suite: nosuch\n").encode(), "unknown task suite"),
    ("deep nesting", b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n", None),
    ("tab indent", b"experiments:\n\tfz: {}\n", "invalid YAML"),
]


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    root = tmp_path / "experiments"
    root.mkdir()
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(root))
    return root


@pytest.mark.parametrize(("label", "content", "mentions"), BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_bad_registry_file_is_one_clean_error(label: str, content: bytes, mentions: str | None, registry: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (registry / "bad.yaml").write_bytes(content)
    result = run_cli(["experiments"], capsys)
    if label == "markup description":  # valid: the text must come out verbatim
        assert result.code == 0, result.err
        assert "[/bold] [red" in result.out
        return
    assert_clean_error(result, mentions=mentions)
    assert "bad.yaml" in result.err


def test_directory_and_dangling_link_named_yaml(registry: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (registry / "x.yaml").mkdir()
    assert_clean_error(run_cli(["experiments"], capsys), mentions="is a directory")
    (registry / "x.yaml").rmdir()
    (registry / "y.yaml").symlink_to(registry / "missing")
    assert_clean_error(run_cli(["experiments"], capsys), mentions="dangling")


def test_oversized_file_is_refused_quickly(registry: Path) -> None:
    tasks = "".join(f"    - {{name: t{i}, formula: F a, layout_seed: {i}}}\n" for i in range(200_000))
    (registry / "big.yaml").write_text("suites:\n  s:\n    description: x\n    env: toy\n    gamma: 0.9\n    tasks:\n" + tasks)
    result = run_cli_capped(["experiments"], memory_mb=2048, timeout=30, env={"LTLX_EXPERIMENTS": str(registry)})
    assert_clean_error(result, mentions="bytes")


@pytest.mark.parametrize(
    ("setting", "mentions"),
    [
        ("seed=-1", "2**32"), (f"seed={2**70}", "2**32"), ("agent.updates_per_step=.nan", "finite"),
        ("eval_suite=nosuch", "unknown task suite"), ("env.name=zones", "is for env"), ("device=cuda:abc", "device"),
        ("seed", "KEY=VALUE"), ("seed=[", "invalid YAML"), ("agent.sac.hidden=[]", "hidden"),
    ],
)  # fmt: skip
def test_bad_set_override_is_one_clean_error(setting: str, mentions: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert_clean_error(run_cli(["experiments", "toy", "--set", setting], capsys), mentions=mentions)


@pytest.mark.parametrize(("args", "mentions"), [(["--seed", "-1"], "2**32"), (["--seed", str(2**70)], "2**32"), (["--device", "cuda:abc"], "device")])
def test_bad_train_settings_are_refused_before_training(args: list[str], mentions: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert_clean_error(run_cli(["train", "toy", "--results", str(tmp_path / "results"), *args], capsys), mentions=mentions)
