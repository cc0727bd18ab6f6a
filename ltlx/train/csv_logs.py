"""The CSV logs of a run (metrics.csv, goals.csv, hypotheses.csv, ...), crash-safe across resumes.

Each log's columns are fixed by its first row; every row is flushed as it is written, so a killed
process loses at most the row it was writing. On resume a log is cut back to the rows it had at
the checkpoint (the resumed run writes the later ones again) by rebuilding it beside the original
and renaming it over it: a kill at any instant leaves either the old or the rebuilt file, never a
truncated one.
"""

from __future__ import annotations

import csv
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any


class ResumeError(ValueError):
    """A run folder lacks what its checkpoint says it has (a log deleted or cut short)."""


class CsvLog:
    """One CSV log, appended row by row."""

    def __init__(self, path: Path, keep_rows: int | None) -> None:
        """`keep_rows`: None for a new log; else the rows to keep of an existing one (resume)."""
        self.path = path
        self.fieldnames: list[str] | None = None
        self.rows = 0
        if keep_rows is not None:
            self._cut_back(keep_rows)
        self._file: IO[str] | None = None
        self._writer: csv.DictWriter[str] | None = None

    def _cut_back(self, keep: int) -> None:
        if not self.path.exists():
            if keep:
                raise ResumeError(f"{self.path} is missing, but the checkpoint counts {keep} rows in it")
            return
        try:
            with self.path.open(newline="", encoding="utf-8") as f:
                reader = csv.DictReader(f)
                rows = [row for _, row in zip(range(keep), reader, strict=False)]
                fieldnames = list(reader.fieldnames or [])
        except (UnicodeDecodeError, csv.Error) as err:
            raise ResumeError(f"{self.path} is not a readable CSV log ({err})") from None
        if len(rows) < keep or any(None in row or None in row.values() for row in rows):
            raise ResumeError(f"{self.path} has {len(rows)} complete rows, but the checkpoint counts {keep}")
        if keep == 0:
            self.path.unlink()
            return
        fd, tmp = tempfile.mkstemp(prefix=self.path.name + ".", suffix=".tmp", dir=self.path.parent)
        try:
            with os.fdopen(fd, "w", newline="", encoding="utf-8") as f:
                writer = csv.DictWriter(f, fieldnames=fieldnames)
                writer.writeheader()
                writer.writerows(rows)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        self.fieldnames, self.rows = fieldnames, keep

    def append(self, row: Mapping[str, Any]) -> None:
        if self._writer is None:
            new = self.fieldnames is None
            if new:
                self.fieldnames = list(row.keys())
            self._file = self.path.open("a", newline="", encoding="utf-8")
            self._writer = csv.DictWriter(self._file, fieldnames=self.fieldnames, restval="")
            if new:
                self._writer.writeheader()
        assert self._file is not None
        self._writer.writerow(row)
        self._file.flush()
        self.rows += 1

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file, self._writer = None, None


class CsvLogs:
    """The named CSV logs of one run folder (a context manager that closes them)."""

    def __init__(self, run_dir: Path, names: Iterable[str], *, keep_rows: Mapping[str, int] | None) -> None:
        """`keep_rows`: None for a new run; on resume, each log's rows at the checkpoint."""
        self._logs = {name: CsvLog(run_dir / name, None if keep_rows is None else int(keep_rows.get(name, 0))) for name in names}

    def append(self, name: str, row: Mapping[str, Any]) -> None:
        self._logs[name].append(row)

    def counts(self) -> dict[str, int]:
        return {name: log.rows for name, log in self._logs.items()}

    def flush(self) -> None:
        for log in self._logs.values():
            if log._file is not None:
                log._file.flush()
                os.fsync(log._file.fileno())

    def __enter__(self) -> CsvLogs:
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None) -> None:
        for log in self._logs.values():
            log.close()
