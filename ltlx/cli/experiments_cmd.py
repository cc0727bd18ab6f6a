"""`ltlx experiments`: list the registry, or show one entry fully resolved."""

from __future__ import annotations

import yaml
import typer
from rich.console import Console
from rich.table import Table

from ltlx.cli.errors import CliError
from ltlx.config.registry import load_registry
from ltlx.config.strict import ConfigError, to_plain


def experiments_command(
    name: str | None = typer.Argument(None, help="An experiment or task-suite name; omit to list all."),
    overrides: list[str] = typer.Option([], "--set", help="Override a key of the entry, e.g. --set seed=3 --set env.num_envs=8 (re-validated)."),
) -> None:
    """List the YAML experiment registry (experiments/*.yaml), or show one entry resolved."""
    try:
        registry = load_registry()
        if name is None:
            if overrides:
                raise CliError("--set needs an experiment NAME")
            console = Console(highlight=False)
            table = Table(title="experiments", title_justify="left")
            for col in ("name", "method", "env", "steps", "eval suite", "description"):
                table.add_column(col)
            for exp in sorted(registry.experiments.values(), key=lambda e: e.name):
                table.add_row(exp.name, exp.method, exp.env.name, f"{exp.total_steps:,}", exp.eval_suite or "-", exp.description)
            console.print(table)
            suites = Table(title="task suites", title_justify="left")
            for col in ("name", "env", "tasks", "gamma", "description"):
                suites.add_column(col)
            for s in sorted(registry.suites.values(), key=lambda s: s.name):
                suites.add_row(s.name, s.env, str(len(s.tasks)), f"{s.gamma:g}", s.description)
            console.print(suites)
            return
        if name in registry.experiments:
            entry = registry.experiment(name, overrides)
            source = registry.sources[f"experiments/{name}"]
        elif name in registry.suites:
            if overrides:
                raise CliError("--set applies to experiments, not task suites")
            entry = registry.suite(name)
            source = registry.sources[f"suites/{name}"]
        else:
            known = sorted(registry.experiments) + sorted(registry.suites)
            raise CliError(f"unknown experiment or suite {name!r} (known: {', '.join(known)})")
    except ConfigError as err:
        raise CliError(str(err)) from None
    print(f"# {name} (from {source})")
    print(yaml.safe_dump(to_plain(entry), sort_keys=False, allow_unicode=True), end="")
