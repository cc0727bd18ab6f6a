"""The `ltlx` root command. Every subcommand shares one engine (ltlx.taskgraph, ltlx.config, ...)."""

from __future__ import annotations

import os
import sys

import typer

try:  # recent typer vendors click as typer._click (click itself is then not installed)
    from typer._click import exceptions as click_exceptions
except ImportError:  # pragma: no cover - older typer depends on click
    from click import exceptions as click_exceptions  # type: ignore[no-redef]

from ltlx.cli.compile_cmd import compile_command
from ltlx.cli.errors import EXIT_BAD_INPUT, CliError, report
from ltlx.cli.eval_cmd import eval_command
from ltlx.cli.experiments_cmd import experiments_command
from ltlx.cli.inspect_cmd import inspect_command
from ltlx.cli.train_cmd import train_command
from ltlx.cli.plot_cmd import plot_command

app = typer.Typer(
    name="ltlx",
    help="Structured exploration in RL by hypothesising co-safe LTL formulas: compile, train, evaluate, plot.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)
app.command("compile")(compile_command)
app.command("experiments")(experiments_command)
app.command("train")(train_command)
app.command("inspect")(inspect_command)
app.command("eval")(eval_command)
app.command("plot")(plot_command)


def main(argv: list[str] | None = None) -> int:
    """Console entry point: bad input → one line on stderr and exit code 2, never a traceback."""
    try:
        app(args=argv, prog_name="ltlx", standalone_mode=False)
    except CliError as err:
        report(err)
        return EXIT_BAD_INPUT
    except click_exceptions.UsageError as err:
        if type(err).__name__ == "NoArgsIsHelpError":  # bare `ltlx`: typer has printed the help
            return 0
        command = err.ctx.command_path if err.ctx else "ltlx"
        print(f"error: {err.format_message()} (see '{command} --help')", file=sys.stderr)
        return EXIT_BAD_INPUT
    except typer.Exit as err:
        return int(err.exit_code)
    except typer.Abort:
        print("error: aborted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `ltlx ... | head`: the reader left; not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at interpreter exit
        return 0
    except SystemExit as err:  # typer exits on its own for a few conditions (e.g. a broken pipe in --help)
        return err.code if isinstance(err.code, int) else 1
    return 0


def run() -> None:
    """The `ltlx` console script."""
    sys.exit(main())


if __name__ == "__main__":
    run()
