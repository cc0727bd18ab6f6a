"""Evaluation results as a tidy CSV: one row per episode, appended crash-safely.

Columns, in this order (the schema every eval file has):

    run, method, seed, env_step, suite, task, layout_seed, episode,
    success, violation, steps, discounted_return

- `run`: the run folder's name (or the scripted method's name); `method`: ltlx, random, oracle, ...;
  `seed`: the run's training seed (the unit Figure 3 averages over); `env_step`: env steps of the
  evaluated checkpoint; `episode`: index within one evaluation (episode e runs task e mod n_tasks).
- `success`, `violation`: 1 or 0; `steps`: env steps T of the episode; `discounted_return`:
  R · γ^(T−1) (see `ltlx.eval.stats.discounted_return`).

Infinite-horizon tasks add two columns after these (`INFINITE_COLUMNS`), in files that hold at
least one such episode:

    accepting_visits, rejecting_sink

- `accepting_visits`: labels of the episode after which the best run of the task's automaton was
  in an accepting state (`ltlx.automaton.runs.AcceptingRuns`; at most T + 1);
- `rejecting_sink`: 1 if every run was rejected (a rejecting sink was hit, e.g. `G !c` broken;
  the episode then ends there), else 0.

In those rows `violation` equals `rejecting_sink`, and `success` is 1 when the episode reached its
horizon with at least one accepting visit and no rejecting sink. Co-safe rows leave both new
cells empty. A file of co-safe rows only keeps exactly the 12 columns above, so every existing
file and reader is unchanged; the writer appends the two columns (rewriting the file once) when
its first infinite-horizon row arrives.

Every complete line of a file is checked against the schema when it is read or appended to:
UTF-8, the header, all columns, `seed` and `layout_seed` integers in [0, 2**32) (as the registry
allows), `env_step`, `episode` and `steps` integers in [0, 2**63), `success`/`violation` 0 or 1,
`discounted_return` a number in [-1, 1], `accepting_visits` empty or an integer in [0, 2**63),
`rejecting_sink` empty, 0 or 1. The first problem is an `EvalCsvError` naming the file,
line and column.

`EvalCsvWriter` appends: each row is written, flushed and fsynced before the next one, so a killed
process loses at most the row it was writing. On opening an existing file that passes the check, a
last line without its newline (a row cut off by a crash) is removed and the rows already present
are remembered: appending a row whose key (run, suite, env_step, episode) is present is a no-op,
so a resumed training run does not duplicate its evaluations. A file that fails the check is left
exactly as it is.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import astuple, dataclass, fields
from pathlib import Path
from types import TracebackType
from typing import Any

from ltlx.config.schema import SEED_LIMIT

__all__ = [
    "ALL_COLUMNS",
    "checkpoint_csv_path",
    "checkpoint_csvs",
    "COLUMNS",
    "INFINITE_COLUMNS",
    "EpisodeRow",
    "EvalCsvError",
    "EvalCsvWriter",
    "curve_csv_path",
    "file_columns",
    "find_eval_csvs",
    "keep_evaluations_through",
    "learning_curve_csvs",
    "parquet_available",
    "read_eval_csv",
    "read_eval_csvs",
    "write_parquet",
]


@dataclass(frozen=True, slots=True)
class EpisodeRow:
    """One evaluated episode (field order = CSV column order)."""

    run: str
    method: str
    seed: int
    env_step: int
    suite: str
    task: str
    layout_seed: int
    episode: int
    success: bool
    violation: bool
    steps: int
    discounted_return: float
    accepting_visits: int | None = None
    """Infinite-horizon tasks only (None for co-safe ones)."""
    rejecting_sink: bool | None = None
    """Infinite-horizon tasks only (None for co-safe ones)."""

    @property
    def key(self) -> tuple[str, str, int, int]:
        return (self.run, self.suite, self.env_step, self.episode)

    @property
    def infinite(self) -> bool:
        return self.accepting_visits is not None or self.rejecting_sink is not None

    def to_record(self, columns: Sequence[str] | None = None) -> list[str]:
        """The row's cells for a file with `columns` (default: `COLUMNS`, or `ALL_COLUMNS` for an
        infinite-horizon row)."""
        wanted = columns if columns is not None else (ALL_COLUMNS if self.infinite else COLUMNS)
        if len(wanted) == len(COLUMNS) and self.infinite:
            raise ValueError("an infinite-horizon row needs the accepting_visits and rejecting_sink columns")
        values = astuple(self)
        out = []
        for f, v in zip(fields(self), values, strict=True):
            if f.name not in wanted:
                continue
            if f.name in ("success", "violation"):
                out.append("1" if v else "0")
            elif f.name == "discounted_return":
                out.append(repr(float(v)))
            elif f.name in INFINITE_COLUMNS:
                out.append("" if v is None else str(int(v)))
            else:
                out.append(str(v))
        return out


INFINITE_COLUMNS: tuple[str, ...] = ("accepting_visits", "rejecting_sink")
"""Appended after `COLUMNS` in files that hold infinite-horizon episodes."""
COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(EpisodeRow) if f.name not in INFINITE_COLUMNS)
"""The columns of every evaluation file (the whole schema of a file of co-safe episodes)."""
ALL_COLUMNS: tuple[str, ...] = COLUMNS + INFINITE_COLUMNS


class EvalCsvError(ValueError):
    """The file is not an ltlx evaluation CSV, or a complete line of it is malformed."""


def curve_csv_path(run_dir: str | os.PathLike[str], suite: str) -> Path:
    """Where a run's learning-curve evaluations of `suite` go: RUN/eval/<suite>.csv."""
    return Path(run_dir) / "eval" / f"{suite}.csv"


def checkpoint_csv_path(run_dir: str | os.PathLike[str], suite: str, env_step: int) -> Path:
    """Where `ltlx eval` puts its evaluation of a run's checkpoint at `env_step` on `suite`:
    RUN/eval/<suite>.step<N>.csv."""
    return Path(run_dir) / "eval" / f"{suite}.step{int(env_step)}.csv"


def checkpoint_csvs(run_dir: str | os.PathLike[str]) -> dict[Path, int]:
    """A run folder's `checkpoint_csv_path` files, each with the checkpoint step it evaluated."""
    found = {}
    for path in (Path(run_dir) / "eval").glob("*.step*.csv"):
        step = path.stem.rpartition(".step")[2]
        if step.isdigit():
            found[path] = int(step)
    return found


def _header_line(columns: Sequence[str] = COLUMNS) -> str:
    return ",".join(columns) + "\n"


# What each checked column may hold; the other columns are free text.
_INT_LIMITS = {"seed": SEED_LIMIT, "layout_seed": SEED_LIMIT, "env_step": 2**63, "episode": 2**63, "steps": 2**63}
_LIMIT_TEXT = {SEED_LIMIT: "2**32", 2**63: "2**63"}
_FLAGS = ("success", "violation")
_OPTIONAL = {"accepting_visits": "int", "rejecting_sink": "flag"}
"""Infinite-horizon columns: empty in co-safe rows."""
_LAYOUTS = {",".join(COLUMNS): COLUMNS, ",".join(ALL_COLUMNS): ALL_COLUMNS}
_DIGITS = re.compile(r"[0-9]{1,19}")  # 19 digits hold every int64; longer strings never reach int()
# A plain decimal number, as `repr(float)` writes it and pandas parses it: no spaces, `_`, `nan`,
# or non-ASCII digits, which Python's float() would accept but the reader's parser would not.
_DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def _cell_problem(column: str, value: str) -> str | None:
    """What the schema expects instead of `value` in `column`, or None if it allows it."""
    if column in _INT_LIMITS:
        limit = _INT_LIMITS[column]
        if _DIGITS.fullmatch(value) is None or int(value) >= limit:
            return f"expected an integer in [0, {_LIMIT_TEXT[limit]})"
    elif column in _FLAGS:
        if value not in ("0", "1"):
            return "expected 0 or 1"
    elif column == "discounted_return":
        number = float(value) if _DECIMAL.fullmatch(value) else math.nan
        if not -1.0 <= number <= 1.0:  # R ∈ {1, 0, −1} times γ^k ≤ 1; NaN fails this too
            return "expected a number in [-1, 1]"
    elif column in _OPTIONAL and value != "":
        if _OPTIONAL[column] == "flag" and value not in ("0", "1"):
            return "expected empty, 0 or 1"
        if _OPTIONAL[column] == "int" and (_DIGITS.fullmatch(value) is None or int(value) >= 2**63):
            return "expected empty or an integer in [0, 2**63)"
    return None


def _header_error(path: Path, first_line: str) -> EvalCsvError:
    return EvalCsvError(f"{path}: not an ltlx evaluation CSV (header {first_line[:80]!r}, expected {','.join(COLUMNS)!r})")


def file_columns(path: str | os.PathLike[str]) -> tuple[str, ...]:
    """The columns of an existing evaluation CSV (`COLUMNS` or `ALL_COLUMNS`; EvalCsvError if neither)."""
    p = Path(path)
    with open(p, "rb") as fh:
        first = fh.readline().decode("utf-8", errors="backslashreplace").rstrip("\r\n")
    if first not in _LAYOUTS:
        raise _header_error(p, first)
    return _LAYOUTS[first]


def _checked_rows(path: Path, data: bytes) -> list[list[str]]:
    """The rows of `data` (complete lines of an eval CSV, header first), each checked against the
    schema; EvalCsvError naming the file, line and column of the first problem."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise EvalCsvError(f"{path}:{line}: not UTF-8 text (byte {data[err.start]:#04x} at offset {err.start})") from None
    if not text:
        return []
    nul = text.find("\x00")
    if nul >= 0:  # what a crash can leave in place of lost blocks; never in a row ltlx wrote
        line = text.count("\n", 0, nul) + 1
        raise EvalCsvError(f"{path}:{line}: not CSV text (a NUL byte)")
    columns = _LAYOUTS.get(text.splitlines()[0])
    if columns is None:
        raise _header_error(path, text.splitlines()[0])
    checked = [(j, c) for j, c in enumerate(columns) if c in _INT_LIMITS or c in _FLAGS or c in _OPTIONAL or c == "discounted_return"]
    reader = csv.reader(io.StringIO(text))
    rows = []
    try:
        next(reader)
        for row in reader:
            if len(row) != len(columns):
                raise EvalCsvError(f"{path}:{reader.line_num}: expected {len(columns)} columns, got {len(row)}")
            for j, column in checked:
                problem = _cell_problem(column, row[j])
                if problem is not None:
                    shown = row[j] if len(row[j]) <= 40 else row[j][:40] + "..."
                    raise EvalCsvError(f"{path}:{reader.line_num}: column {column!r} is {shown!r}; {problem}")
            rows.append(row)
    except csv.Error as err:  # e.g. a field over csv's size limit
        raise EvalCsvError(f"{path}:{reader.line_num}: not CSV ({err})") from None
    return rows


def _repair(path: Path) -> list[list[str]]:
    """Check the complete lines, then drop a cut-off last line; return the rows (as strings)."""
    with open(path, "rb+") as fh:
        data = fh.read()
        cut = data.rfind(b"\n") + 1 if data and not data.endswith(b"\n") else len(data)
        if cut == 0 and data and not any(_header_line(c).encode().startswith(data) for c in _LAYOUTS.values()):
            raise _header_error(path, data.decode("utf-8", errors="backslashreplace").splitlines()[0])
        rows = _checked_rows(path, data[:cut])
        if cut < len(data):  # only now: a file that is not an eval CSV must not lose a byte
            fh.truncate(cut)
            fh.flush()
            os.fsync(fh.fileno())
    return rows


class EvalCsvWriter:
    """Append-only, crash-safe writer of `EpisodeRow`s (see the module docstring)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        existing = _repair(self.path) if self.path.exists() else []
        self.columns = file_columns(self.path) if self.path.exists() and self.path.stat().st_size else COLUMNS
        """The file's layout: `COLUMNS` until an infinite-horizon row arrives, then `ALL_COLUMNS`."""
        self._keys: set[tuple[str, str, int, int]] = set()
        for row in existing:
            record = dict(zip(self.columns, row, strict=True))
            self._keys.add((record["run"], record["suite"], int(record["env_step"]), int(record["episode"])))
        self._fh = open(self.path, "a", encoding="utf-8", newline="")
        if self._fh.tell() == 0:
            self._write(_header_line(self.columns))

    def _widen(self) -> None:
        """Rewrite the file with the infinite-horizon columns appended (empty in the rows already
        there), atomically: a crash leaves the old file or the new one."""
        from ltlx.files import write_text_atomic

        self._fh.close()
        rows = _checked_rows(self.path, self.path.read_bytes())
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        buf.write(_header_line(ALL_COLUMNS))
        for row in rows:
            writer.writerow(row + [""] * len(INFINITE_COLUMNS))
        write_text_atomic(self.path, buf.getvalue())
        self.columns = ALL_COLUMNS
        self._fh = open(self.path, "a", encoding="utf-8", newline="")

    def _write(self, text: str) -> None:
        self._fh.write(text)
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def __contains__(self, key: object) -> bool:
        return key in self._keys

    def complete(self, run: str, suite: str, env_step: int, episodes: int) -> bool:
        """True if episodes 0 .. episodes−1 of this evaluation are all in the file already."""
        return all((run, suite, env_step, e) in self._keys for e in range(episodes))

    def append(self, row: EpisodeRow) -> bool:
        """Write one row durably; False (and nothing written) if its key is already present."""
        if row.key in self._keys:
            return False
        if row.infinite and self.columns != ALL_COLUMNS:
            self._widen()
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(row.to_record(self.columns))
        self._write(buf.getvalue())
        self._keys.add(row.key)
        return True

    def extend(self, rows: Iterable[EpisodeRow]) -> int:
        """Append several rows; returns how many were new."""
        return sum(self.append(r) for r in rows)

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> EvalCsvWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


def keep_evaluations_through(path: str | os.PathLike[str], step: int, *, run: str) -> int:
    """Rewrite an evaluation CSV (atomically) with only its rows of checkpoints up to `step`,
    each named as `run`'s: a fork's copy of its source's learning curve, which is the fork's own
    history up to the step it starts from. A cut-off last line is dropped as on every opening;
    a file that fails the schema check is an EvalCsvError and is left as it is. Returns the
    number of rows kept."""
    from ltlx.files import write_text_atomic

    path = Path(path)
    rows = _repair(path)
    if not rows and not path.stat().st_size:
        return 0
    columns = file_columns(path)
    at_step, named = columns.index("env_step"), columns.index("run")
    buf = io.StringIO()
    buf.write(_header_line(columns))
    writer = csv.writer(buf, lineterminator="\n")
    kept = [row for row in rows if int(row[at_step]) <= step]
    for row in kept:
        writer.writerow([run if j == named else cell for j, cell in enumerate(row)])
    write_text_atomic(path, buf.getvalue())
    return len(kept)


_DTYPES: dict[str, Any] = {
    "run": "string",
    "method": "string",
    "seed": "int64",
    "env_step": "int64",
    "suite": "string",
    "task": "string",
    "layout_seed": "int64",
    "episode": "int64",
    "success": "int64",
    "violation": "int64",
    "steps": "int64",
    "discounted_return": "float64",
    "accepting_visits": "Int64",
    "rejecting_sink": "Int64",
}


def read_eval_csv(path: str | os.PathLike[str]) -> Any:
    """An evaluation CSV as a pandas DataFrame with the schema's dtypes (success/violation as bool).

    A cut-off last line (a crash while writing) is ignored; the file itself is not modified. Every
    other line must pass the schema check (module docstring), or EvalCsvError.
    """
    import pandas as pd

    path = Path(path)
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        data = data[: data.rfind(b"\n") + 1]
    if not data:
        raise _header_error(path, "")
    _checked_rows(path, data)
    try:
        df = pd.read_csv(
            io.StringIO(data.decode("utf-8")), dtype=_DTYPES, keep_default_na=False, na_values={c: [""] for c in INFINITE_COLUMNS}
        )
    except ValueError as err:
        raise EvalCsvError(f"{path}: malformed evaluation CSV ({str(err).splitlines()[0]})") from None
    df["success"] = df["success"].astype(bool)
    df["violation"] = df["violation"].astype(bool)
    return df


def read_eval_csvs(paths: Sequence[str | os.PathLike[str]]) -> Any:
    """Several evaluation CSVs concatenated (rows with the same key are kept once, the first)."""
    import pandas as pd

    frames = [read_eval_csv(p) for p in paths]
    if not frames:
        return pd.DataFrame({c: pd.Series(dtype=_DTYPES[c]) for c in COLUMNS})
    if any(INFINITE_COLUMNS[0] in f.columns for f in frames):  # co-safe files get empty cells
        frames = [f if INFINITE_COLUMNS[0] in f.columns else f.assign(**{c: pd.Series([pd.NA] * len(f), dtype="Int64") for c in INFINITE_COLUMNS}) for f in frames]
    df = pd.concat(frames, ignore_index=True)
    return df.drop_duplicates(subset=["run", "suite", "env_step", "episode"], keep="first").reset_index(drop=True)


def parquet_available() -> bool:
    """pandas can write Parquet only with pyarrow or fastparquet installed."""
    return any(importlib.util.find_spec(name) is not None for name in ("pyarrow", "fastparquet"))


def write_parquet(df: Any, path: str | os.PathLike[str]) -> Path | None:
    """Write `df` as Parquet beside the CSV (atomically); None, writing nothing, without an engine."""
    if not parquet_available():
        return None
    from ltlx.files import atomic_path

    target = Path(path)
    with atomic_path(target) as tmp:
        df.to_parquet(tmp, index=False)
    return target


def learning_curve_csvs(run_dir: str | os.PathLike[str]) -> list[Path]:
    """A run folder's learning curves, RUN/eval/<suite>.csv, sorted (not `ltlx eval`'s
    <suite>.step<N>.csv files, nor unfinished atomic writes, whose stems have dots too)."""
    return sorted(f for f in (Path(run_dir) / "eval").glob("*.csv") if "." not in f.stem)


def find_eval_csvs(path: str | os.PathLike[str]) -> list[Path]:
    """The evaluation CSVs that `path` names: the file itself; for a run folder, its learning
    curves RUN/eval/<suite>.csv (not the RUN/eval/<suite>.step<N>.csv files of `ltlx eval`);
    for any other folder, the *.csv files in it."""
    p = Path(path)
    if p.is_file():
        return [p]
    if not p.is_dir():
        raise FileNotFoundError(f"{p}: no such file or folder")
    if (p / "eval").is_dir():
        return learning_curve_csvs(p)
    return sorted(p.glob("*.csv"))
