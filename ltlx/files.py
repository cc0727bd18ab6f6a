"""Crash-safe file writing: write to a temporary file beside the target, then rename over it.

A reader (or a resumed run) therefore sees either the old file or the complete new one, never a
half-written file.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path


class OutputPathError(ValueError):
    """The target cannot be written (a folder, under a regular file, read-only, /proc, ...); the
    message is one line naming the path and why."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success it replaces `path` atomically.

    The temporary file is removed whatever happens in the body; failures to create the folder,
    the temporary file or the final rename are OutputPathErrors naming `path`.
    """
    target = Path(path)
    if target.is_dir():
        raise OutputPathError(f"cannot write {target}: it is a directory")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=target.parent)
    except OSError as err:
        raise OutputPathError(f"cannot write {target}: {_reason(err, target)}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the file the usual permissions
        os.replace(tmp, target)
    except OSError as err:
        raise OutputPathError(f"cannot write {target}: {_reason(err, target)}") from None
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)


def is_temporary(name: str) -> bool:
    """Whether `name` is that of a file an atomic write has not renamed into place yet:
    `atomic_path`'s `.NAME.XXXX.tmp.SUFFIX` or a checkpoint's `NAME.XXXX.tmp`."""
    return name.endswith(".tmp") or ".tmp." in name


def _reason(err: OSError, target: Path) -> str:
    if isinstance(err, FileExistsError | NotADirectoryError):
        blocking = next((p for p in target.parents if p.exists() and not p.is_dir()), None)
        if blocking is not None:
            return f"{blocking} is a file, not a folder"
    return err.strerror or str(err)


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


def write_csv_atomic(path: str | os.PathLike[str], columns: Sequence[str], rows: Iterable[Mapping[str, object]]) -> None:
    """A CSV with a header of `columns` and one line per row (a mapping over those columns)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text_atomic(path, buffer.getvalue())


def read_csv_rows(path: str | os.PathLike[str], required: Iterable[str] = (), kind: str = "") -> list[dict[str, str]]:
    """The rows of a CSV file with a header line, each a mapping from column to text.
    ValueError "PATH: not a KIND CSV (no … column)" if the header lacks one of `required`."""
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = set(required) - set(reader.fieldnames or ())
        if missing:
            raise ValueError(f"{path}: not a {kind} CSV (no {', '.join(sorted(missing))} column)")
        return list(reader)
