"""Shared by the commands that take formulas: compile with friendly errors."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from ltlx.cli.errors import CliError
from ltlx.envs.catalog import EnvInfo, env_info
from ltlx.taskgraph.goals import GoalSpace

if TYPE_CHECKING:
    from ltlx.config.schema import ExperimentConfig, TaskSuite
    from ltlx.ltl.spot_backend import TranslationBudget
    from ltlx.taskgraph.compile import CompiledFormula


def resolve_env(name: str | None) -> EnvInfo | None:
    if name is None:
        return None
    try:
        return env_info(name)
    except KeyError as err:
        raise CliError(str(err.args[0])) from None


def resolve_goal_space(value: str) -> GoalSpace:
    try:
        return GoalSpace(value)
    except ValueError:
        raise CliError(f"unknown goal space {value!r}; choose one of {', '.join(s.value for s in GoalSpace)}") from None


def compile_or_explain(
    text: str,
    goal_space: GoalSpace,
    env: EnvInfo | None = None,
    props: Sequence[str] | None = None,
    budget: TranslationBudget | None = None,
    *,
    infinite: bool = False,
    exclusive: bool = False,
) -> CompiledFormula:
    """compile_formula, with every failure turned into a CliError naming the formula.

    User text is first translated once in a child process held to `budget` (default
    `TranslationBudget()`), so no formula can hang or exhaust the caller. `infinite`: accept
    infinite-horizon formulas too (`compile_formula(..., infinite=True)`). `exclusive`: read the
    goals under `env`'s exclusive propositions (`EnvInfo.exclusive`).
    """
    # Spot loads here, on the first formula, not when a command module is imported (`--help`).
    from ltlx.taskgraph.compile import (
        FormulaSyntaxError,
        NotCoSafeError,
        UnknownPropositionError,
        UnsupportedFormulaError,
        compile_formula,
    )
    from ltlx.ltl.spot_backend import TranslationBudget, TranslationBudgetError, check_budget

    propositions = props if props is not None else (env.propositions if env else None)
    aliases = dict(env.aliases) if env else None
    try:
        check_budget(text, budget or TranslationBudget())
        return compile_formula(
            text, goal_space, propositions=propositions, aliases=aliases, infinite=infinite,
            exclusive=env.exclusive if exclusive and env else (),
        )  # fmt: skip
    except FormulaSyntaxError as err:
        caret = " " * err.column + "^" * max(1, err.length)
        raise CliError(f"cannot parse {text!r}: {err}", ("  " + text, "  " + caret)) from None
    except UnknownPropositionError as err:
        where = f" of env {env.name!r}" if env and props is None else ""
        raise CliError(
            f"{text!r} uses unknown proposition{'s' if len(err.unknown) > 1 else ''} {', '.join(err.unknown)}; "
            f"valid propositions{where}: {', '.join(err.valid)}"
        ) from None
    except (NotCoSafeError, UnsupportedFormulaError, TranslationBudgetError) as err:
        raise CliError(str(err)) from None


def check_device(device: str) -> None:
    """Refuse a malformed device name, or a CUDA device this machine does not have."""
    from ltlx.config.schema import DEVICE_PATTERN

    if not DEVICE_PATTERN.fullmatch(device):
        raise CliError(f"device {device!r}: expected cpu, cuda or cuda:N (N a GPU index)")
    if device == "cpu":
        return
    import torch

    if not torch.cuda.is_available():
        raise CliError(f"device {device!r}: CUDA is not available on this machine (torch {torch.__version__}); use --device cpu")
    index = int(device.partition(":")[2] or 0)
    if index >= torch.cuda.device_count():
        raise CliError(f"device {device!r}: this machine has {torch.cuda.device_count()} CUDA device(s)")


def check_run_config(config: ExperimentConfig, suites: Mapping[str, TaskSuite], source: str) -> None:
    """What the registry load leaves to run time, because it needs Spot, the simulator or torch:
    every formula of the eval suite compiles for its env, the env accepts `env.kwargs`, and the
    device exists. Called when `train` or `eval` resolves a run, before any work starts."""
    from ltlx.config.registry import check_env_kwargs
    from ltlx.config.strict import ConfigError
    from ltlx.eval.evaluate import SuiteCompileError, compile_suite

    try:
        check_env_kwargs(config.env, f"{source}: experiments.{config.name}")
    except ConfigError as err:
        raise CliError(str(err)) from None
    for name in config.eval_suites:
        if name not in suites:
            continue
        try:
            compile_suite(suites[name], config.task_graph.goal_space, exclusive=config.task_graph.exclusive)
        except SuiteCompileError as err:
            key = "eval_suite" if name == config.eval_suite else "extra_eval_suites"
            raise CliError(f"{source}: experiments.{config.name}.{key}: {err}") from None
    check_device(config.device)
