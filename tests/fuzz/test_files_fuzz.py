"""Damaged, foreign and out-of-range files in run folders and eval CSVs, through the real CLI: every
loader (`ltlx eval --run`, `ltlx inspect`, `ltlx train --resume`) and CSV reader (`ltlx plot`,
`ltlx eval --compare`, `ltlx eval --out` appending) answers with exit code 2, one `error:` line
naming the file, no traceback, and leaves every file that was already there byte for byte as it was."""

from __future__ import annotations

import io
import json
import shutil
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest
import torch
import torch.serialization
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlx.cli.app import main
from ltlx.eval.results_csv import COLUMNS, EpisodeRow, EvalCsvWriter
from ltlx.train.checkpoint import FORMAT
from tests.fuzz.harness import Outcome, assert_clean_error, run_cli

# method -> (experiment, steps, eval suite, the files its loader reads)
RUNS = {
    "ltlx": ("toy", 400, "toy", ("policy.pt",)),
    "gcrl-ltl": ("toy-gcrl", 300, "toy-continuous", ("checkpoint.pt", "gcrl.json")),
    "ltl2action": ("toy-ltl2action", 300, "toy", ("checkpoint.pt",)),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One tiny real training run per method, trained through the CLI."""
    results = tmp_path_factory.mktemp("runs")
    found = {}
    for method, (experiment, steps, _, _) in RUNS.items():
        assert main(["train", experiment, "--steps", str(steps), "--results", str(results)]) == 0
        (found[method],) = (results / "runs" / experiment).iterdir()
    return found


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _copy(run: Path, tmp_path: Path) -> Path:
    target = tmp_path / run.name
    shutil.copytree(run, target)
    return target


def _torch_bytes(obj: object) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


class _NotWeights:
    """Pickled as code: `weights_only` loading must refuse it."""


def _zip_bytes() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("archive/data.pkl", b"not a pickle")
    return buf.getvalue()


def _without(key: str) -> Callable[[bytes], bytes]:
    def damage(data: bytes) -> bytes:
        payload = torch.load(io.BytesIO(data), weights_only=True)
        del payload[key]
        return _torch_bytes(payload)

    return damage


def _retag(tag: str) -> Callable[[bytes], bytes]:
    def damage(data: bytes) -> bytes:
        return _torch_bytes({**torch.load(io.BytesIO(data), weights_only=True), "format": tag})

    return damage


def _replace(key: str, value: object) -> Callable[[bytes], bytes]:
    def damage(data: bytes) -> bytes:
        return _torch_bytes({**torch.load(io.BytesIO(data), weights_only=True), key: value})

    return damage


# label -> damage(original bytes) -> new bytes; (substring the error line must hold)
TORCH_DAMAGE: dict[str, tuple[Callable[[bytes], bytes], str]] = {
    "empty": (lambda d: b"", "damaged"),
    "truncated half": (lambda d: d[: len(d) // 2], "damaged"),
    "truncated 100": (lambda d: d[:100], "damaged"),
    "random bytes": (lambda d: bytes(range(256)) * 40, "damaged"),
    "plain zip": (lambda d: _zip_bytes(), "damaged"),
    "json text": (lambda d: b'{"format": "ltlx.policy/1"}\n', "damaged"),
    "pickled code": (lambda d: _torch_bytes({"format": "x", "obj": _NotWeights()}), "damaged"),
    "foreign state dict": (lambda d: _torch_bytes({"weight": torch.ones(3)}), "no ltlx format tag"),
    "a list": (lambda d: _torch_bytes([1, 2, 3]), "no ltlx format tag"),
    "other format": (_retag("ltlx.run/1"), "format 'ltlx.run/1'"),
    "no agent": (_without("agent"), "has no 'agent' entry"),
    "agent not a dict": (_replace("agent", [1, 2]), "is not an"),
    "agent of wrong shape": (_replace("agent", {"q.0.weight": torch.ones(2, 2)}), "is not an"),
}
POLICY_ONLY: dict[str, tuple[Callable[[bytes], bytes], str]] = {
    "no step": (_without("step"), "has no 'step' entry"),
    "step a string": (_replace("step", "400"), "is not an ltlx.policy/1 file"),
    "a run checkpoint": (_retag(FORMAT), f"format {FORMAT!r}"),
}
JSON_DAMAGE: dict[str, tuple[Callable[[bytes], bytes], str]] = {
    "empty": (lambda d: b"", "Expecting value"),
    "truncated": (lambda d: d[: len(d) // 2], "not a gcrl-ltl metadata file"),
    "latin1": (lambda d: d.replace(b'"a"', '"\xe4"'.encode("latin-1")), "UnicodeDecodeError"),
    "a list": (lambda d: b"[1, 2]", "not a gcrl-ltl metadata file"),
    "nan threshold": (lambda d: json.dumps({**json.loads(d), "value_threshold": float("nan")}).encode(), "NaN is not a finite number"),
    "no sac": (lambda d: json.dumps({k: v for k, v in json.loads(d).items() if k != "sac"}).encode(), "has no 'sac' entry"),
    "obs_dim text": (lambda d: json.dumps({**json.loads(d), "obs_dim": "eight"}).encode(), "not a gcrl-ltl metadata file"),
    "obs_dim off": (lambda d: json.dumps({**json.loads(d), "obs_dim": json.loads(d)["obs_dim"] + 1}).encode(), "checkpoint.pt is not an"),
    "unknown sac key": (lambda d: json.dumps({**json.loads(d), "sac": {**json.loads(d)["sac"], "nosuch": 1}}).encode(), "nosuch"),
}

# (method, file, damage label) for every loader and every damage that applies to its file
CASES = [
    (method, name, label)
    for method, (_, _, _, names) in RUNS.items()
    for name in names
    for label in (JSON_DAMAGE if name.endswith(".json") else {**TORCH_DAMAGE, **(POLICY_ONLY if name == "policy.pt" else {})})
]


def _damage_for(name: str, label: str) -> tuple[Callable[[bytes], bytes], str]:
    return JSON_DAMAGE[label] if name.endswith(".json") else {**TORCH_DAMAGE, **POLICY_ONLY}[label]


def _eval_args(method: str, run: Path) -> list[str]:
    return ["eval", "--tasks", RUNS[method][2], "--run", str(run), "--episodes", "1"]


def _inspect_args(run: Path) -> list[str]:
    return ["inspect", "F a", "--run", str(run)]


@pytest.mark.parametrize(("method", "name", "label"), CASES, ids=[f"{m}-{n}-{lb}" for m, n, lb in CASES])
def test_damaged_run_file_is_one_clean_error(
    method: str, name: str, label: str, runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = _copy(runs[method], tmp_path)
    damage, mentions = _damage_for(name, label)
    (run / name).write_bytes(damage((run / name).read_bytes()))
    before = _snapshot(run)
    commands = [_eval_args(method, run)] + ([_inspect_args(run)] if name == "policy.pt" else [])
    for args in commands:
        result = run_cli(args, capsys)
        assert_clean_error(result, mentions=mentions)
        assert f"{run / name}" in result.err and "weights_only" not in result.err
        assert _snapshot(run) == before


def _claim_cuda(path: Path) -> None:
    """Rewrite a torch file as a GPU machine saves it: every storage tagged with device cuda:0."""
    payload = torch.load(path, weights_only=True)
    original = torch.serialization.location_tag
    torch.serialization.location_tag = lambda storage: "cuda:0"  # type: ignore[assignment]
    try:
        torch.save(payload, path)
    finally:
        torch.serialization.location_tag = original  # type: ignore[assignment]


@pytest.mark.parametrize("method", list(RUNS))
def test_files_saved_on_a_gpu_load_on_the_cpu(method: str, runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _copy(runs[method], tmp_path)
    name = RUNS[method][3][0]
    _claim_cuda(run / name)
    if not torch.cuda.is_available():  # the file really asks for a GPU: a plain load fails here
        with pytest.raises(RuntimeError, match="CUDA"):
            torch.load(run / name, weights_only=True)
    for args in [_eval_args(method, run)] + ([_inspect_args(run)] if name == "policy.pt" else []):
        result = run_cli(args, capsys)
        assert result.code == 0, result.err[-2000:]


@pytest.mark.parametrize(
    ("args", "mentions"),
    [(["--device", "cuda:abc"], "expected cpu, cuda or cuda:N"), (["--device", "gpu"], "expected cpu, cuda or cuda:N")]
    + ([] if torch.cuda.is_available() else [(["--device", "cuda"], "CUDA is not available"), (["--device", "cuda:1"], "CUDA is not available")]),
)
def test_bad_device_is_one_clean_error(args: list[str], mentions: str, runs: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert_clean_error(run_cli([*_inspect_args(runs["ltlx"]), *args], capsys), mentions=mentions)
    assert_clean_error(run_cli([*_eval_args("ltlx", runs["ltlx"]), *args], capsys), mentions=mentions)


def test_policy_of_another_env_is_refused_by_inspect(runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _copy(runs["ltlx"], tmp_path)
    config = (run / "config.resolved.yaml").read_text()
    assert "goal_space: full" in config
    (run / "config.resolved.yaml").write_text(config.replace("goal_space: full", "goal_space: reach"))
    before = _snapshot(run)
    assert_clean_error(run_cli(_inspect_args(run), capsys), mentions="is the file from another run?")
    assert _snapshot(run) == before


@pytest.mark.parametrize(
    ("name", "content", "mentions"),
    [
        ("metrics.csv", b"garbage\x00\xff,,\n1,2\n", "metrics.csv"),
        ("metrics.csv", b"", "metrics.csv"),
        ("checkpoint.pt", bytes(range(256)) * 16, "checkpoint.pt is damaged"),
        ("checkpoint.pt", b"", "checkpoint.pt is damaged"),
    ],
    ids=["metrics garbage", "metrics empty", "checkpoint random", "checkpoint empty"],
)
def test_train_resume_on_a_damaged_run_is_one_clean_error(
    name: str, content: bytes, mentions: str, runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = _copy(runs["ltlx"], tmp_path)
    (run / name).write_bytes(content)
    before = _snapshot(run)
    assert_clean_error(run_cli(["train", "--resume", str(run)], capsys), mentions=mentions)
    assert _snapshot(run) == before


# ---- hypothesis: random truncations and byte flips of the real files --------------------------


def _acceptable(result: Outcome, path: Path) -> None:
    """A flip inside tensor data can leave a loadable file (exit 0); anything else is a clean error naming it."""
    if result.code != 0:
        assert_clean_error(result)
        assert str(path) in result.err


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_truncations_and_flips_of_run_files(data: st.DataObject, runs: dict[str, Path], tmp_path_factory: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]) -> None:
    method = data.draw(st.sampled_from(list(RUNS)))
    name = data.draw(st.sampled_from(RUNS[method][3]))
    run = _copy(runs[method], tmp_path_factory.mktemp("flip"))
    original = (run / name).read_bytes()
    if data.draw(st.booleans()):
        damaged = original[: data.draw(st.integers(0, len(original) - 1))]
    else:
        damaged = bytearray(original)
        for at in data.draw(st.lists(st.integers(0, len(original) - 1), min_size=1, max_size=8)):
            damaged[at] ^= data.draw(st.integers(1, 255))
        damaged = bytes(damaged)
    (run / name).write_bytes(damaged)
    before = _snapshot(run)
    args = _inspect_args(run) if name == "policy.pt" else _eval_args(method, run)
    result = run_cli(args, capsys)
    _acceptable(result, run / name)
    if result.code != 0:
        assert _snapshot(run) == before


# ---- eval CSVs ------------------------------------------------------------------------------------

HEADER = ",".join(COLUMNS)
GOOD_ROWS = [
    EpisodeRow("r", "random", 0, 0, "toy", f"t{i}", 3, i, i % 2 == 0, False, 7 + i, 0.9 ** (6 + i) if i % 2 == 0 else 0.0) for i in range(4)
]


def _good_csv(path: Path) -> Path:
    with EvalCsvWriter(path) as writer:
        writer.extend(GOOD_ROWS)
    return path


def _set_cell(path: Path, line: int, column: str, value: str) -> None:
    lines = path.read_text().splitlines(keepends=True)
    cells = lines[line - 1].rstrip("\n").split(",")
    cells[COLUMNS.index(column)] = value
    lines[line - 1] = ",".join(cells) + "\n"
    path.write_text("".join(lines))


BAD_CELLS = [
    ("success", "nan"), ("success", ""), ("success", "2"), ("violation", "-1"), ("seed", str(2**70)),
    ("seed", str(2**32)), ("steps", "-3"), ("steps", ""), ("steps", "1e3"), ("episode", "9" * 5000),
    ("env_step", str(2**63)), ("layout_seed", "0x10"), ("discounted_return", "inf"), ("discounted_return", "nan"),
    ("discounted_return", "1.5"), ("discounted_return", "-1e309"), ("discounted_return", ""),
]  # fmt: skip
BAD_FILES: list[tuple[str, bytes, str]] = [
    ("latin1", (HEADER + "\nr,random,0,0,toy,caf\xe9,3,0,1,0,7,0.5\n").encode("latin-1"), ":2: not UTF-8"),
    ("utf16", (HEADER + "\n").encode("utf-16"), "not UTF-8"),
    ("png", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x10", "not"),
    ("random bytes", bytes(range(256)) * 4, "not"),
    ("nul byte", (HEADER + "\nr,random,0,0,toy,t\x00,3,0,1,0,7,0.5\n").encode(), ":2: not CSV"),
    ("nul block", (HEADER + "\nr,random,0,0,toy,t,3,0,1,0,7,0.5\n").encode() + b"\x00" * 4096 + b"\n", ":3: not CSV"),
    ("open quote", (HEADER + '\nr,random,0,0,toy,"t,3,0,1,0,7,0.5\n').encode(), ":2: expected 12 columns"),
    ("huge field", (HEADER + "\nr,random,0,0,toy," + "t" * 200_000 + ",3,0,1,0,7,0.5\n").encode(), ":2: not CSV"),
    ("blank line", (HEADER + "\n\nr,random,0,0,toy,t,3,0,1,0,7,0.5\n").encode(), ":2: expected 12 columns"),
    ("extra column", (HEADER + "\nr,random,0,0,toy,t,3,0,1,0,7,0.5,9\n").encode(), ":2: expected 12 columns"),
    ("other header", b"a,b,c\n1,2,3\n", "not an ltlx evaluation CSV"),
]


def _csv_commands(path: Path, tmp_path: Path) -> list[list[str]]:
    """The three commands that read an existing eval CSV: plot, compare, and eval appending to it."""
    return [
        ["plot", str(path), "--out", str(tmp_path / "fig.png")],
        ["eval", "--compare", str(path)],
        ["eval", "--tasks", "toy", "--method", "random", "--episodes", "1", "--out", str(path)],
    ]


def _assert_csv_refused(path: Path, tmp_path: Path, mentions: str, capsys: pytest.CaptureFixture[str]) -> None:
    before = path.read_bytes()
    for args in _csv_commands(path, tmp_path):
        result = run_cli(args, capsys)
        assert_clean_error(result, mentions=mentions)
        assert str(path) in result.err
        assert path.read_bytes() == before
        assert not (tmp_path / "fig.png").exists() and not path.with_suffix(".parquet").exists()


@pytest.mark.parametrize(("column", "value"), BAD_CELLS, ids=[f"{c}={v[:12]}" for c, v in BAD_CELLS])
def test_out_of_schema_csv_value_names_file_line_and_column(column: str, value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _good_csv(tmp_path / "eval.csv")
    _set_cell(path, 4, column, value)
    _assert_csv_refused(path, tmp_path, f"eval.csv:4: column {column!r}", capsys)


@pytest.mark.parametrize(("label", "content", "mentions"), BAD_FILES, ids=[f[0] for f in BAD_FILES])
def test_damaged_csv_file_is_one_clean_error(label: str, content: bytes, mentions: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "eval.csv"
    path.write_bytes(content)
    _assert_csv_refused(path, tmp_path, mentions, capsys)


def test_valid_csv_with_a_cut_off_last_row_is_still_read_and_repaired(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _good_csv(tmp_path / "eval.csv")
    complete = path.read_bytes()
    path.write_bytes(complete + b"r,random,0,0,toy,t9,3,9,1")  # a crash in the middle of a row
    assert run_cli(["eval", "--compare", str(path)], capsys).code == 0
    assert path.read_bytes() == complete + b"r,random,0,0,toy,t9,3,9,1"  # readers leave it alone
    result = run_cli(_csv_commands(path, tmp_path)[2], capsys)
    assert result.code == 0, result.err
    assert path.read_bytes().startswith(complete) and b"t9" not in path.read_bytes()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    line=st.integers(2, 1 + len(GOOD_ROWS)),
    column=st.sampled_from(["seed", "env_step", "layout_seed", "episode", "success", "violation", "steps", "discounted_return"]),
    value=st.one_of(
        st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters=',"\r\n\x00'), max_size=30),
        st.integers(min_value=-(2**80), max_value=2**80).map(str),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
    ),
)
def test_any_csv_value_is_either_in_the_schema_or_named(
    line: int, column: str, value: str, tmp_path_factory: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]
) -> None:
    tmp_path = tmp_path_factory.mktemp("csv")
    path = _good_csv(tmp_path / "eval.csv")
    _set_cell(path, line, column, value)
    before = path.read_bytes()
    result = run_cli(["eval", "--compare", str(path)], capsys)
    if result.code == 0:  # the value is one the schema allows
        assert column != "discounted_return" or -1 <= float(value) <= 1
        assert column == "discounted_return" or (value.isascii() and value.isdigit())
        return
    assert_clean_error(result, mentions=f"eval.csv:{line}: column {column!r}")
    assert path.read_bytes() == before


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(content=st.binary(max_size=400), keep_header=st.booleans())
def test_random_bytes_as_csv(content: bytes, keep_header: bool, tmp_path_factory: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]) -> None:
    tmp_path = tmp_path_factory.mktemp("bytes")
    path = tmp_path / "eval.csv"
    path.write_bytes((HEADER + "\n").encode() * keep_header + content)
    before = path.read_bytes()
    for args in _csv_commands(path, tmp_path)[:2]:
        result = run_cli(args, capsys)
        if result.code != 0:
            assert_clean_error(result)
        assert path.read_bytes() == before
