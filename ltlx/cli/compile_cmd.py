"""`ltlx compile`: formulas → automata → task graphs, as tables, JSON, Graphviz or pictures."""

from __future__ import annotations

import enum
import json
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.console import Console
from rich.markup import escape

from ltlx.cli.compiling import compile_or_explain, resolve_env, resolve_goal_space
from ltlx.cli.errors import CliError, report
from ltlx.cli.output import console as output_console
from ltlx.cli.output import table
from ltlx.files import atomic_path, write_text_atomic
from ltlx.ltl.templates import TEMPLATES, template
from ltlx.taskgraph.goals import GoalSpace

# Spot and networkx load inside the functions that compile, export or plan, so `--help` stays fast.
if TYPE_CHECKING:
    from ltlx.taskgraph.compile import CompiledFormula
    from ltlx.taskgraph.plan import Plan


class OutputFormat(str, enum.Enum):
    table = "table"
    json = "json"
    jsonl = "jsonl"
    dot = "dot"


OUT_SUFFIXES = (".png", ".svg", ".pdf", ".dot", ".json")


def _formulas(formulas: list[str], from_file: Path | None, template_name: str | None, fill: str | None) -> list[str]:
    texts = list(formulas)
    if from_file is not None:
        try:
            lines = from_file.read_bytes().decode("utf-8").splitlines()
        except OSError as err:
            raise CliError(f"cannot read {from_file}: {err.strerror}") from None
        except UnicodeDecodeError as err:
            line = err.object[: err.start].count(b"\n") + 1
            raise CliError(f"{from_file}:{line}: not UTF-8 text (byte {err.object[err.start]:#04x})") from None
        texts += [line.strip() for line in lines if line.strip() and not line.lstrip().startswith("#")]
    if (template_name is None) != (fill is None):
        raise CliError("--template and --fill go together, e.g. --template sequence-2 --fill J,W")
    if template_name is not None and fill is not None:
        try:
            t = template(template_name)
        except KeyError as err:
            raise CliError(str(err.args[0])) from None
        args = [a.strip() for a in fill.split(",") if a.strip()]
        if len(args) != t.arity:
            raise CliError(f"template {t.name!r} ({t.pattern}) takes {t.arity} propositions, --fill gave {len(args)}")
        texts.append(t.fill(args))
    if not texts:
        raise CliError("no formula given: pass FORMULA, --from-file FILE or --template NAME --fill a,b")
    return texts


def _plan(c: CompiledFormula) -> Plan | None:
    """The unit-weight plan: a path to a goal node, or for infinite tasks a lasso."""
    from ltlx.taskgraph.plan import lasso_path, shortest_path

    return lasso_path(c.task_graph) if c.task_graph.infinite else shortest_path(c.task_graph)


def _render_table(console: Console, c: CompiledFormula) -> None:
    a, g = c.automaton, c.task_graph
    # Everything below that derives from the formula is user text: rich would read a proposition
    # named "[red]" as a style tag, so it is escaped.
    console.print(f"[bold]{escape(c.formula)}[/bold]   normalized: {escape(c.normalized)}   propositions: {escape(', '.join(c.propositions)) or '-'}")
    kind = {"buchi": ", deterministic Büchi (infinite horizon)", "ldba": ", limit-deterministic Büchi with ε-jumps (infinite horizon)"}
    states = table(f"automaton: {a.num_states} states, initial {a.initial}{kind.get(a.acceptance, '')}", ("state", "role", "edge → dst", "guard"))
    for q in range(a.num_states):
        role = ", ".join(
            r for r, on in (("initial", q == a.initial), ("accepting", q in a.accepting), ("accepting (Büchi)", q in a.buchi),
                            ("rejecting", q in a.rejecting)) if on
        )  # fmt: skip
        rows = [(f"→ {e.dst}", escape(e.guard)) for e in a.out_edges(q)] + [(f"→ {d}", "ε (the policy's jump)") for d in a.epsilon_targets(q)]
        for i, (dst, guard) in enumerate(rows):
            states.add_row(str(q) if i == 0 else "", role if i == 0 else "", dst, guard)
        states.add_section()
    console.print(states)
    tg = table(f"task graph (goal space {g.goal_space.value}): l_e(e) goals per edge", ("edge", "kind", "goals (any one traverses the edge)"))
    for e in g.edges:
        kind = "[red]violation[/red]" if e.violation else ("ε-jump" if e.epsilon else ("stay" if e.stay else "plannable"))
        if (e.src, e.dst) in g.accepting_cycle_edges:
            kind += ", [green]accepting cycle[/green]"
        tg.add_row(f"{e.src} → {e.dst}", kind, escape("\n".join(str(goal) for goal in e.goals)) or "-")
    console.print(tg)
    nodes = table("nodes: l_n(n)", ("node", "l_n"))
    for n in g.nodes:
        tag = " (goal)" if n.id in g.goal_nodes else (" (accepting)" if n.id in g.accepting_nodes else (" (rejecting)" if n.id in g.rejecting else ""))
        nodes.add_row(f"{n.id}{tag}", escape(n.label))
    console.print(nodes)
    if g.dropped:
        dropped = table(f"dropped: {len(g.dropped)}", ("edge", "goal", "why"))
        for d in g.dropped:
            dropped.add_row(f"{d.src} → {d.dst}", escape(str(d.goal)) if d.goal else "-", escape(d.reason))
        console.print(dropped)
    plan = _plan(c)
    if plan is None:
        what = "lasso (a path to an accepting cycle)" if g.infinite else "path from the initial node to a goal node"
        console.print(f"[red]no {what} survives[/red]")
    elif plan.loop is not None:
        prefix = " → ".join(map(str, plan.nodes[: plan.loop + 1]))
        cycle = " → ".join(map(str, plan.nodes[plan.loop :]))
        console.print(f"lasso survives: prefix [green]{prefix}[/green], then round and round [green]{cycle}[/green] (unit weights)")
        for i, s in enumerate(plan.steps):
            what = "ε-jump" if s.epsilon else ("stay: " + escape(str(s.goal)) if s.stay else escape(str(s.goal)))
            console.print(f"  {'cycle' if i >= plan.loop else 'prefix'} {s.src} → {s.dst}: {what}")
    else:
        route = " → ".join(map(str, plan.nodes))
        console.print(f"path to a goal node survives: [green]{route}[/green] ({len(plan.steps)} edges, unit weights)")
        for s in plan.steps:
            console.print(f"  {s.src} → {s.dst}: {escape(str(s.goal))}")
    console.print()


def _write_out(out: Path, c: CompiledFormula) -> None:
    from ltlx.taskgraph.export import compiled_to_json, task_graph_to_dot

    suffix = out.suffix.lower()
    if suffix == ".dot":
        write_text_atomic(out, task_graph_to_dot(c))
    elif suffix == ".json":
        write_text_atomic(out, json.dumps(compiled_to_json(c), indent=2) + "\n")
    else:
        import matplotlib.pyplot as plt

        from ltlx.plots.taskgraph import draw_task_graph

        plan = _plan(c)
        # Proposition names are user text: a `$` must not start matplotlib's mathtext.
        with plt.rc_context({"text.parse_math": False}):
            fig = draw_task_graph(c, path=plan.nodes if plan else ())
            with atomic_path(out) as tmp:
                fig.savefig(tmp, format=suffix.lstrip("."), dpi=150, bbox_inches="tight")
        plt.close(fig)


def compile_command(
    formulas: list[str] = typer.Argument(None, help="LTL formulas in Spot syntax: co-safe ('!y U (w & (!j U r))') or infinite-horizon ('GF j & GF w & G !y', 'FG y').", show_default=False),
    from_file: Path | None = typer.Option(None, "--from-file", "-f", help="Read formulas from FILE, one per line ('#' starts a comment); bad lines are reported and skipped."),
    template_name: str | None = typer.Option(None, "--template", "-t", help=f"Build the formula from a template: {', '.join(TEMPLATES)}."),
    fill: str | None = typer.Option(None, "--fill", help="Comma-separated propositions (or literals like !a) for --template."),
    goal_space: str = typer.Option(GoalSpace.FULL.value, "--goal-space", "-g", help="Goal types the policy can pursue (§3.1): reach, reach+reach_neg, reach+maintain_neg, full. Goals outside it are dropped."),
    env: str | None = typer.Option(None, "--env", "-e", help="Check propositions against this env (zones, zones-deepltl, minigrid, toy); its aliases (j → J) apply."),
    props: str | None = typer.Option(None, "--props", help="Check propositions against this comma-separated list instead."),
    exclusive: bool = typer.Option(False, "--exclusive", help="With --env: read the goals knowing which propositions never hold together (ZoneEnv's zones never overlap), as `task_graph.exclusive` does: goals no label satisfies are dropped, implied literals left out."),
    fmt: OutputFormat = typer.Option(OutputFormat.table, "--format", help="table (rich), json (one object), jsonl (one per formula), dot (Graphviz)."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Also write the task graph of the (single) formula to FILE: .png/.svg/.pdf drawing, .dot or .json."),
    time_limit: float = typer.Option(10.0, "--time-limit", help="Seconds one formula's translation may take; beyond it the formula fails (Spot's translation is exponential in the worst case)."),
    max_states: int = typer.Option(5000, "--max-states", help="Automaton states one formula may translate to; beyond it the formula fails."),
) -> None:
    """Compile LTL formulas into deterministic automata and task graphs (Algorithm 1).

    Shows every automaton edge, the reach/maintain goals of each task-graph edge (Table 1), what the
    goal space dropped, and whether a path to a goal node survives. Infinite-horizon formulas
    (GF, FG, ...) compile into (limit-)deterministic Büchi automata: accepting nodes, stay edges,
    ε-jumps and accepting cycles are shown, and a lasso (prefix + cycle) instead of a path.
    """
    from ltlx.taskgraph.export import compiled_to_json, task_graph_to_dot

    from ltlx.ltl.spot_backend import TranslationBudget

    try:
        budget = TranslationBudget(seconds=time_limit, max_states=max_states)
    except ValueError as err:
        raise CliError(f"--time-limit/--max-states: {err}") from None
    space = resolve_goal_space(goal_space)
    env_entry = resolve_env(env)
    if exclusive:
        if env_entry is None:
            raise CliError("--exclusive needs --env with exclusive propositions (zones, zones-deepltl)")
        try:
            env_entry.exclusive_groups()
        except ValueError as err:
            raise CliError(f"--exclusive: {err}") from None
    prop_list = sorted({p.strip() for p in props.split(",") if p.strip()}) if props is not None else None
    texts = _formulas(formulas or [], from_file, template_name, fill)
    if out is not None:
        if out.suffix.lower() not in OUT_SUFFIXES:
            raise CliError(f"--out {out}: unsupported file type; use one of {', '.join(OUT_SUFFIXES)}")
        if len(texts) != 1:
            raise CliError(f"--out draws one task graph, but {len(texts)} formulas were given")
    if fmt is OutputFormat.json and len(texts) != 1:
        raise CliError(f"--format json prints one object, but {len(texts)} formulas were given; use --format jsonl")

    console = output_console()
    failures: list[CliError] = []
    for text in texts:
        try:
            compiled = compile_or_explain(text, space, env_entry, prop_list, budget, infinite=True, exclusive=exclusive)
        except CliError as err:
            if len(texts) == 1:
                raise
            failures.append(err)
            if fmt is OutputFormat.jsonl:
                print(json.dumps({"formula": text, "error": err.message}))
            else:
                report(err)
            continue
        if fmt is OutputFormat.table:
            _render_table(console, compiled)
        elif fmt is OutputFormat.json:
            print(json.dumps(compiled_to_json(compiled)))
        elif fmt is OutputFormat.jsonl:
            print(json.dumps(compiled_to_json(compiled)))
        else:
            print(task_graph_to_dot(compiled), end="")
        if out is not None:
            _write_out(out, compiled)
            print(f"wrote {out}", file=__import__("sys").stderr)
    if failures:
        raise CliError(f"{len(failures)} of {len(texts)} formulas failed (reported above)")
