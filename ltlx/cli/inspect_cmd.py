"""`ltlx inspect FORMULA --run RUN_DIR`: what a trained explorer makes of a formula's task graph.

Shows the plausibility of every goal the graph's edges rest on, each edge goal's value and weight,
what was pruned and why (implausible goals, unreachable nodes), and the planned path (for an
infinite-horizon formula the planned lasso, `lasso_path` over the same weights); `--out` draws the
graph in the style of Figure 2 (pruned edges dashed, weights on edges).
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

from ltlx.cli.compiling import check_device, compile_or_explain
from ltlx.cli.errors import CliError
from ltlx.cli.output import OutputFormat, console, print_json, table
from ltlx.config.run_dir import load_run_config
from ltlx.config.strict import ConfigError
from ltlx.envs.catalog import ENVS
from ltlx.files import atomic_path

OUT_SUFFIXES = (".png", ".svg", ".pdf")


def _flag(v: bool | None) -> str:
    return "?" if v is None else ("[green]yes[/green]" if v else "[red]no[/red]")


def _state_label(at: str, propositions: tuple[str, ...], novelty: str) -> frozenset[str]:
    """The true propositions `--at` names (comma-separated), checked against the env's and the run's novelty rule."""
    if novelty != "from-state":
        raise CliError(f"--at needs a run trained with explorer.novelty: from-state (this one counts novelty {novelty!r}, one number per goal)")
    names = frozenset(p.strip() for p in at.split(",") if p.strip())
    unknown = sorted(names - set(propositions))
    if unknown:
        raise CliError(f"--at: unknown proposition {', '.join(unknown)}; the env's are {', '.join(propositions)}")
    return names


def inspect_command(
    formula: str = typer.Argument(..., help="An LTL formula (co-safe or infinite-horizon) over the run's env propositions (aliases allowed)."),
    run: Path = typer.Option(..., "--run", help="A training run folder (with policy.pt)."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Also draw the annotated task graph to FILE (.png/.svg/.pdf)."),
    device: str = typer.Option("cpu", "--device", help="torch device for the critic."),
    fmt: OutputFormat = typer.Option(OutputFormat.table, "--format", help="table, or json (one object: goals, edges, pruning, plan)."),
    at: str | None = typer.Option(
        None, "--at", metavar="P,Q,...",
        help="Also give each goal's novelty from a state where exactly these propositions hold ('' for none), "
        "as a run trained with explorer.novelty: from-state draws its hypotheses there.",
    ),
) -> None:
    """Plausibility, edge values and weights, pruning and the planned path of FORMULA under a trained agent."""
    from ltlx.explorer.goal_stats import sub_condition
    from ltlx.explorer.policy import POLICY_NAME, load_explorer, planning_weight
    from ltlx.run_files import RunFileError
    from ltlx.explorer.recombination import mastered

    if out is not None and out.suffix.lower() not in OUT_SUFFIXES:
        raise CliError(f"--out {out}: unsupported file type; use one of {', '.join(OUT_SUFFIXES)}")
    check_device(device)
    try:
        config = load_run_config(run)
    except ConfigError as err:
        raise CliError(str(err)) from None
    if not (run / POLICY_NAME).is_file():
        raise CliError(f"{run} has no {POLICY_NAME} yet (it is written at the first checkpoint)")
    env = ENVS[config.env.name]
    compiled = compile_or_explain(formula, config.task_graph.goal_space, env, infinite=True, exclusive=config.task_graph.exclusive)
    try:
        explorer, payload = load_explorer(run / POLICY_NAME, device)
    except RunFileError as err:
        raise CliError(str(err)) from None
    trained_on = (explorer.layout.propositions, explorer.layout.space)
    if trained_on != (env.propositions, config.task_graph.goal_space):
        raise CliError(
            f"{run / POLICY_NAME} holds an explorer for propositions {', '.join(trained_on[0])} and goal space {trained_on[1].value}, "
            f"but the run is for env {env.name!r} ({', '.join(env.propositions)}) with goal space {config.task_graph.goal_space.value}: "
            "is the file from another run?"
        )
    from ltlx.taskgraph.plan import lasso_path

    planning = explorer.planning_evaluator()  # as `ltlx eval` judges and values the edges
    ann = planning.annotate(compiled)
    graph = compiled.task_graph
    # Planned as `ltlx eval` plans it before the first step: forced edges judged by entry labels.
    plan = lasso_path(graph, graph.initial, planning_weight(explorer, compiled, ann.weight, lambda: (-1, frozenset()))) if graph.infinite else ann.plan
    out_console = console()
    report = {"formula": compiled.formula, "normalized": compiled.normalized, "run": str(run), "step": payload["step"],
              "goals": [], "edges": [], "dropped": [], "unreachable": [], "plan": None}  # fmt: skip

    tracker, verdicts = explorer.tracker, planning.verdicts
    here = _state_label(at, env.propositions, explorer.config.novelty) if at is not None else None
    edge_goals = {g for e in graph.edges if not e.violation for g in e.goals}
    relevant = [k for k, h in enumerate(tracker.goals) if any(sub_condition(h, g) for g in edge_goals)]
    nov, rew, rate = tracker.novelty(), tracker.mean_reward(), tracker.success_rate()
    row = explorer.labels.row(here) if here is not None else None
    # at `--at`: each goal's novelty there, and whether it holds there (then it is not drawn there)
    nov_here, holds_here = (tracker.novelty_at(row), tracker.achieved(row)) if row is not None else (None, None)
    master = set(mastered(tracker, explorer.config.tau_mastered, explorer.config.min_attempts))
    here_column = () if here is None else (f"novelty at {{{', '.join(sorted(here))}}}",)
    goals = table("goals the edges rest on (tracked)", ("goal", "N", "novelty", *here_column, "R", "success", "observed", "reachable", "controllable", "passive", "max V_seek", "gap", "plausible"))
    for k in relevant:
        g = tracker.goals[k]
        v = verdicts[g]
        report["goals"].append({
            "goal": str(g), "mastered": k in master, "count": v.count, "novelty": nov[k], "reward": rew[k], "success": rate[k],
            "observed": v.observed, "reachable": v.reachable, "controllable": v.controllable, "passive": v.passive,
            "reach_value": v.reach_value, "gap": v.gap, "plausible": v.plausible, "unsampled": v.unsampled,
            **({} if nov_here is None or holds_here is None else {"novelty_at": nov_here[k], "holds_at": bool(holds_here[k])}),
        })  # fmt: skip
        goals.add_row(
            str(g) + (" (mastered)" if k in master else "") + (" (unsampled by the fit)" if v.unsampled else ""), str(v.count), f"{nov[k]:.4f}",
            *(() if nov_here is None or holds_here is None else (f"{nov_here[k]:.4f}" + (" (holds: not drawn)" if holds_here[k] else ""),)),
            f"{rew[k]:.3f}",
            "-" if math.isnan(rate[k]) else f"{rate[k]:.2f}", _flag(v.observed), _flag(v.reachable),
            _flag(v.controllable), "yes" if v.passive else "no",
            "-" if math.isnan(v.reach_value) else f"{v.reach_value:.3f}", "-" if math.isnan(v.gap) else f"{v.gap:.3f}",
            _flag(v.plausible),
        )  # fmt: skip

    edges = table("edges: v(n, n′) = mean V_seek over stored states of l_n(n); weight = −log v", ("edge", "goal", "value", "weight", "states", "status"))
    for e in graph.edges:
        if e.epsilon and not e.violation:
            report["edges"].append({"src": e.src, "dst": e.dst, "goal": None, "value": None, "weight": 0.0, "states": 0, "status": "epsilon"})
            edges.add_row(f"{e.src} → {e.dst}", "ε (the policy's jump)", "-", "0", "-", "[green]plannable[/green]")
            continue
        if e.violation:
            report["edges"].append({"src": e.src, "dst": e.dst, "goals": [str(g) for g in e.goals], "status": "violation"})
            edges.add_row(f"{e.src} → {e.dst}", "\n".join(map(str, e.goals)), "-", "-", "-", "[red]violation edge (never planned)[/red]")
            continue
        for g in e.goals:
            info = ann.info(e.src, e.dst, g)
            assert info is not None
            status = f"[red]pruned: {info.pruned}[/red]" if info.pruned else "[green]plannable[/green]"
            value = "-" if math.isnan(info.value) else f"{info.value:.3f}"
            weight = "∞" if math.isinf(info.weight) else f"{info.weight:.3f}"
            edges.add_row(f"{e.src} → {e.dst}", str(g), value, weight, str(info.states), status)
            report["edges"].append({"src": e.src, "dst": e.dst, "goal": str(g), "value": info.value, "weight": info.weight,
                                    "states": info.states, "status": f"pruned: {info.pruned}" if info.pruned else "plannable"})  # fmt: skip
    report["dropped"] = [{"src": d.src, "dst": d.dst, "goal": str(d.goal) if d.goal else None, "reason": d.reason} for d in graph.dropped]
    unreachable = sorted(n.id for n in graph.nodes if n.id not in ann.reachable_nodes and n.id not in graph.rejecting)
    report["unreachable"] = unreachable
    if plan is not None:
        report["plan"] = {"nodes": list(plan.nodes), "cost": plan.cost, "loop": plan.loop,
                          "steps": [{"src": s.src, "dst": s.dst, "goal": str(s.goal), "weight": s.weight} for s in plan.steps]}  # fmt: skip
    if fmt is OutputFormat.json:
        print_json(report)
    else:
        out_console.print(f"[bold]{compiled.formula}[/bold]   normalized: {compiled.normalized}   run: {run} (step {payload['step']:,})")
        out_console.print(goals)
        out_console.print(edges)
        for d in graph.dropped:
            out_console.print(f"dropped by the goal space: {d.src} → {d.dst} {d.goal or ''} ({d.reason})")
        if unreachable:
            out_console.print(f"nodes unreachable from the initial node after pruning: {', '.join(map(str, unreachable))}")
        if plan is None:
            what = "lasso (a path to an accepting cycle)" if graph.infinite else "path from the initial node to a goal node"
            out_console.print(f"[red]no {what} survives pruning[/red]")
        else:
            kind = f"planned lasso (cycle from step {plan.loop + 1})" if plan.loop is not None else "planned path"
            out_console.print(f"{kind}: [green]{' → '.join(map(str, plan.nodes))}[/green] (cost {plan.cost:.3f})")
            for s in plan.steps:
                out_console.print(f"  {s.src} → {s.dst}: {'ε' if s.epsilon else s.goal}  (weight {s.weight:.3f})")
    if out is not None:
        import matplotlib.pyplot as plt

        from ltlx.plots.taskgraph import draw_task_graph

        weights: dict[tuple[int, int], float] = {}
        for info in ann.goals:
            if not math.isinf(info.weight):
                key = (info.src, info.dst)
                weights[key] = min(weights.get(key, math.inf), info.weight)
        jumps = {(e.src, e.dst) for e in graph.edges if e.epsilon}  # a jump has no goal to prune
        pruned = [edge for edge in ann.pruned_edges() if edge not in jumps]
        with plt.rc_context({"text.parse_math": False}):  # a `$` in a proposition is not mathtext
            fig = draw_task_graph(compiled, weights=weights, pruned=pruned, path=plan.nodes if plan else ())
            with atomic_path(out) as tmp:
                fig.savefig(tmp, format=out.suffix.lstrip(".").lower(), dpi=150, bbox_inches="tight")
        plt.close(fig)
        if fmt is OutputFormat.table:
            print(out)
