"""The `ltlx` root command. Every subcommand shares one engine (ltlx.taskgraph, ltlx.config, ...)."""

from __future__ import annotations

import errno
import os
import sys

import typer

try:  # recent typer vendors click as typer._click (click itself is then not installed)
    from typer._click import exceptions as click_exceptions
except ImportError:  # pragma: no cover - older typer depends on click
    from click import exceptions as click_exceptions  # type: ignore[no-redef]

from ltlx.cli.compile_cmd import compile_command
from ltlx.cli.errors import EXIT_BAD_INPUT, EXIT_INTERNAL, as_user_error, check_argv, one_line, report, report_internal
from ltlx.cli.eval_cmd import eval_command
from ltlx.cli.experiments_cmd import experiments_command
from ltlx.cli.inspect_cmd import inspect_command
from ltlx.cli.output import fit_help_to_destination
from ltlx.cli.train_cmd import train_command
from ltlx.cli.plot_cmd import plot_command
from ltlx.cli.sweep_cmd import sweep_command

app = typer.Typer(
    name="ltlx",
    help="Structured exploration in RL by hypothesising co-safe LTL formulas: compile, train, evaluate, plot.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    rich_markup_mode="markdown",  # help paragraphs reflow to the width instead of keeping source line breaks
    context_settings={"help_option_names": ["-h", "--help"]},
)
fit_help_to_destination()
app.command("compile")(compile_command)
app.command("experiments")(experiments_command)
app.command("train")(train_command)
app.command("inspect")(inspect_command)
app.command("eval")(eval_command)
app.command("plot")(plot_command)
app.command("sweep")(sweep_command)


_debug = {"on": False}


@app.callback()
def _root(
    debug: bool = typer.Option(False, "--debug", help="On an internal error, print its traceback instead of saving it to a file (also LTLX_DEBUG=1)."),
) -> None:
    """Structured exploration in RL by hypothesising co-safe LTL formulas: compile, train, evaluate, plot."""
    _debug["on"] = _debug["on"] or debug  # LTLX_DEBUG=1, read by main(), also counts


def main(argv: list[str] | None = None) -> int:
    """Console entry point and the CLI's one error boundary (`ltlx.cli.errors`): whatever the user
    caused ends in one `error: …` line and exit code 2, an internal failure in one line naming its
    saved traceback and exit code 1, a reader leaving the pipe (`| head`) quietly in exit code 0."""
    _debug["on"] = os.environ.get("LTLX_DEBUG", "") not in ("", "0")
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        check_argv(args)
        # Outside standalone mode typer *returns* the code of a `typer.Exit` and turns Ctrl-C into
        # Exit(130); commands themselves return None.
        code = app(args=args, prog_name="ltlx", standalone_mode=False)
        sys.stdout.flush()  # a closed pipe surfaces here, inside the boundary, not at interpreter exit
        if isinstance(code, int) and not isinstance(code, bool) and code != 0:
            if code == 130:
                print("error: interrupted", file=sys.stderr)
            return code
    except click_exceptions.UsageError as err:
        if type(err).__name__ == "NoArgsIsHelpError":  # bare `ltlx`: typer has printed the help
            return 0
        command = err.ctx.command_path if err.ctx else "ltlx"
        print(f"error: {one_line(err.format_message())} (see '{command} --help')", file=sys.stderr)
        return EXIT_BAD_INPUT
    except typer.Exit as err:
        return int(err.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `ltlx ... | head`: the reader left; not an error of ours
        _silence_stdout()
        return 0
    except SystemExit as err:
        if _from_rich_broken_pipe(err):  # rich handles a closed pipe itself, with SystemExit(1)
            return 0
        return err.code if isinstance(err.code, int) else EXIT_INTERNAL
    except Exception as err:  # noqa: BLE001 - the boundary: nothing escapes as a traceback
        user = as_user_error(err)
        if user is not None:
            report(user)
            return EXIT_BAD_INPUT
        if isinstance(err, OSError) and err.errno == errno.EPIPE:
            _silence_stdout()
            return 0
        return report_internal(err, _debug["on"])
    return 0


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the flush at interpreter exit cannot raise again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout already closed or replaced (in-process tests)
        pass


def _from_rich_broken_pipe(err: SystemExit) -> bool:
    tb = err.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is not None and tb.tb_frame.f_code.co_name == "on_broken_pipe"


def run() -> None:
    """The `ltlx` console script."""
    sys.exit(main())


if __name__ == "__main__":
    run()
