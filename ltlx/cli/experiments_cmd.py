"""`ltlx experiments`: list the registry, or show one entry fully resolved."""

from __future__ import annotations

import yaml
import typer
from rich.markup import escape  # descriptions are free text, not rich markup

from ltlx.cli.errors import CliError
from ltlx.cli.output import OutputFormat, console, print_json, table
from ltlx.config.registry import Registry, load_registry, source_label
from ltlx.config.strict import ConfigError, to_plain


def _listing(registry: Registry) -> dict[str, list[dict]]:
    experiments = [
        {"name": e.name, "method": e.method, "env": e.env.name, "steps": e.total_steps, "eval_suite": e.eval_suite,
         "description": e.description, "source": source_label(registry.sources[f"experiments/{e.name}"])}
        for e in sorted(registry.experiments.values(), key=lambda e: e.name)
    ]  # fmt: skip
    suites = [
        {"name": s.name, "env": s.env, "tasks": len(s.tasks), "gamma": s.gamma, "description": s.description,
         "source": source_label(registry.sources[f"suites/{s.name}"])}
        for s in sorted(registry.suites.values(), key=lambda s: s.name)
    ]  # fmt: skip
    return {"experiments": experiments, "suites": suites}


def _print_listing(listing: dict[str, list[dict]]) -> None:
    out = console()
    exps = table("experiments", ("name", "method", "env", "steps", "eval suite", "description", "source"), right=("steps",))
    for e in listing["experiments"]:
        exps.add_row(e["name"], e["method"], e["env"], f"{e['steps']:,}", e["eval_suite"] or "-", escape(e["description"]), escape(str(e["source"])))
    out.print(exps)
    suites = table("task suites", ("name", "env", "tasks", "gamma", "description", "source"), right=("tasks", "gamma"))
    for s in listing["suites"]:
        suites.add_row(s["name"], s["env"], str(s["tasks"]), f"{s['gamma']:g}", escape(s["description"]), escape(str(s["source"])))
    out.print(suites)


def experiments_command(
    name: str | None = typer.Argument(None, help="An experiment or task-suite name; omit to list all."),
    overrides: list[str] = typer.Option([], "--set", help="Override a key of the entry, e.g. --set seed=3 --set env.num_envs=8 (re-validated)."),
    fmt: OutputFormat = typer.Option(OutputFormat.table, "--format", help="table, or json (the listing, or the resolved entry)."),
) -> None:
    """List the experiment registry (built-in, plus ./experiments or $LTLX_EXPERIMENTS), or show one entry resolved.

    The built-in registry ships with the package; YAML files under ./experiments (or the folder
    named by LTLX_EXPERIMENTS) add entries or replace built-in ones of the same name. The source
    column says where each entry came from.
    """
    try:
        registry = load_registry()
        if name is None:
            if overrides:
                raise CliError("--set needs an experiment NAME")
            listing = _listing(registry)
            if fmt is OutputFormat.json:
                print_json(listing)
            else:
                _print_listing(listing)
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
    if fmt is OutputFormat.json:
        print_json({"name": name, "source": source_label(source), "entry": to_plain(entry)})
        return
    label = source_label(source)
    print(f"# {name} (from {label}: {source})" if label != str(source) else f"# {name} (from {source})")
    print(yaml.safe_dump(to_plain(entry), sort_keys=False, allow_unicode=True), end="")
