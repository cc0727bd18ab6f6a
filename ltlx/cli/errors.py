"""The CLI's one error boundary: what the user caused is one `error: …` line and exit code 2; an
internal failure is one line naming the file that holds its traceback, and exit code 1."""

from __future__ import annotations

import datetime
import os
import sys
import tempfile
import traceback
from types import TracebackType

from rich.console import Console

EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
stderr = Console(stderr=True, highlight=False, soft_wrap=True)

# Exceptions of lower layers that only bad input raises, by module and class name: the boundary
# checks them without importing their modules (Spot, for one, takes a second to load).
_USER_ERRORS = {
    "ltlx.config.strict": ("ConfigError",),
    "ltlx.files": ("OutputPathError",),
    "ltlx.eval.evaluate": ("SuiteCompileError",),
    "ltlx.ltl.spot_backend": ("FormulaSyntaxError", "UnsupportedFormulaError", "TranslationBudgetError"),
    "ltlx.taskgraph.compile": ("NotCoSafeError", "UnknownPropositionError"),
}


class CliError(Exception):
    """Bad input: `message` is printed as one line; `detail` lines (e.g. a caret) may follow."""

    def __init__(self, message: str, detail: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.message, self.detail = message, detail


def report(err: CliError) -> None:
    print(f"error: {one_line(err.message)}", file=sys.stderr)
    for line in err.detail:
        print(line, file=sys.stderr)


def one_line(text: str) -> str:
    """`text` with line breaks and other control characters shown escaped, so it stays one line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def as_user_error(err: BaseException) -> CliError | None:
    """The CliError that `err` stands for, if only bad input (or the user's files) can cause it."""
    if isinstance(err, CliError):
        return err
    for module, names in _USER_ERRORS.items():
        loaded = sys.modules.get(module)
        if loaded is not None and isinstance(err, tuple(getattr(loaded, n) for n in names)):
            return CliError(str(err))
    if isinstance(err, OSError) and err.filename is not None:
        # A path the user named (or its folder) cannot be read or written: their environment's doing.
        return CliError(f"{err.filename}: {err.strerror or err}")
    return None


def check_argv(argv: list[str]) -> None:
    """Refuse arguments that are not UTF-8: Python keeps their bytes as lone surrogates, which no
    later layer (Spot's bindings, YAML, file names in the run folder) can encode."""
    for i, arg in enumerate(argv, start=1):
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError as err:
            byte = ord(arg[err.start]) - 0xDC00 if 0xDC80 <= ord(arg[err.start]) <= 0xDCFF else ord(arg[err.start])
            raise CliError(f"argument {i} is not valid UTF-8 (byte {byte:#04x} at position {err.start})") from None


def report_internal(err: BaseException, debug: bool) -> int:
    """Print a genuine failure of ltlx: its traceback if `debug`, else one line and a saved file."""
    if debug:
        traceback.print_exception(err)
        return EXIT_INTERNAL
    path = save_traceback(type(err), err, err.__traceback__)
    where = f"; full traceback in {path}" if path else ""
    summary = one_line(f"{type(err).__name__}: {err}")[:300]
    print(f"internal error (a bug in ltlx, not in your input): {summary}{where} (--debug shows it here)", file=sys.stderr)
    return EXIT_INTERNAL


def save_traceback(kind: type[BaseException], err: BaseException, tb: TracebackType | None) -> str | None:
    try:
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        fd, path = tempfile.mkstemp(prefix=f"ltlx-crash-{stamp}-", suffix=".txt")
        with os.fdopen(fd, "w", encoding="utf-8", errors="backslashreplace") as fh:
            fh.write(f"ltlx {' '.join(sys.argv[1:])}\n\n")
            fh.writelines(traceback.format_exception(kind, err, tb))
    except OSError:  # no writable temp folder: the one-line summary is all there is
        return None
    return path
