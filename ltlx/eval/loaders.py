"""Finding the `TaskPolicy` to evaluate: from a run folder (by the run's method) or a scripted method.

- **Run loaders** (`register_run_loader`): `method -> loader(run_dir, device) -> TaskPolicy`. The
  run's method comes from its `config.resolved.yaml`. "ltlx" delegates to the explorer's
  `ltlx.explorer.policy.load_task_policy(run_dir, device)`, "ltl2action", "gcrl-ltl" and "protogoal" to
  the baselines' loaders. A method without a loader is a `PolicyLoadError` (one line, CLI-ready).
- **Scripted methods** (`register_scripted`): `method -> factory(env_name, env_kwargs, seed) ->
  TaskPolicy`, for reference rows without a run: "random" (any env) and "oracle" (toy grid).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym

import ltlx.envs.registry  # noqa: F401  (registers the gymnasium ids)
from ltlx.config.run_dir import load_run_config
from ltlx.config.schema import ExperimentConfig
from ltlx.config.strict import ConfigError
from ltlx.envs.catalog import env_info
from ltlx.envs.zones.params import VARIANTS, variant_params
from ltlx.eval.policies import OraclePolicy, RandomPolicy
from ltlx.eval.protocol import TaskPolicy
from ltlx.eval.zones_oracle import ZoneOracle

# Catalog env name -> ZoneEnv variant the oracle decodes (`ltlx.envs.zones.params.VARIANTS`).
ZONE_VARIANTS = {params.env_name: name for name, params in VARIANTS.items()}

__all__ = [
    "PolicyLoadError",
    "load_run_policy",
    "register_run_loader",
    "register_scripted",
    "run_loaders",
    "scripted_methods",
    "scripted_policy",
]

RunLoader = Callable[[Path, str], TaskPolicy]
ScriptedFactory = Callable[[str, Mapping[str, Any], int], TaskPolicy]

_RUN_LOADERS: dict[str, RunLoader] = {}
_SCRIPTED: dict[str, ScriptedFactory] = {}


class PolicyLoadError(ValueError):
    """No policy can be built for this run or method; the message is one line."""


def register_run_loader(method: str, loader: RunLoader) -> None:
    """Make runs of `method` loadable (the latest registration wins)."""
    _RUN_LOADERS[method] = loader


def register_scripted(method: str, factory: ScriptedFactory) -> None:
    _SCRIPTED[method] = factory


def run_loaders() -> tuple[str, ...]:
    return tuple(sorted(_RUN_LOADERS))


def scripted_methods() -> tuple[str, ...]:
    return tuple(sorted(_SCRIPTED))


def _check(policy: object, what: str) -> TaskPolicy:
    if not isinstance(policy, TaskPolicy):
        raise PolicyLoadError(f"{what} did not return a TaskPolicy (needs reset, act, method, env_step, seed, run)")
    return policy


def load_run_policy(run_dir: str | Path, device: str = "cpu") -> tuple[TaskPolicy, ExperimentConfig]:
    """The trained policy of a run folder and the run's resolved config."""
    run = Path(run_dir)
    try:
        config = load_run_config(run)
    except ConfigError as err:
        raise PolicyLoadError(str(err)) from None
    loader = _RUN_LOADERS.get(config.method)
    if loader is None:
        known = ", ".join(run_loaders()) or "none"
        raise PolicyLoadError(f"run {run} has method {config.method!r}, which has no policy loader yet (loadable methods: {known})")
    try:
        policy = loader(run, device)
    except (FileNotFoundError, ValueError) as err:  # no policy file yet, or not one of ours
        raise PolicyLoadError(str(err).splitlines()[0]) from None
    return _check(policy, f"the {config.method!r} loader"), config


def scripted_policy(method: str, env_name: str, env_kwargs: Mapping[str, Any] | None = None, seed: int = 0) -> TaskPolicy:
    """A reference policy that needs no training ("random", "oracle")."""
    factory = _SCRIPTED.get(method)
    if factory is None:
        raise PolicyLoadError(f"unknown scripted method {method!r} (known: {', '.join(scripted_methods())})")
    return _check(factory(env_name, dict(env_kwargs or {}), seed), f"scripted method {method!r}")


def _load_ltlx(run: Path, device: str) -> TaskPolicy:
    from ltlx.explorer.policy import load_task_policy

    return load_task_policy(run, device)


def _load_ltl2action(run: Path, device: str) -> TaskPolicy:
    from ltlx.baselines.ltl2action.policy import load_task_policy

    return load_task_policy(run, device)


def _load_gcrl(run: Path, device: str) -> TaskPolicy:
    from ltlx.baselines.gcrl.policy import load_task_policy

    return load_task_policy(run, device)


def _load_protogoal(run: Path, device: str) -> TaskPolicy:
    from ltlx.baselines.protogoal.policy import load_task_policy

    return load_task_policy(run, device)


def _random(env_name: str, env_kwargs: Mapping[str, Any], seed: int) -> TaskPolicy:
    env = gym.make(env_info(env_name).gym_id, **env_kwargs)
    try:
        return RandomPolicy(env.action_space, seed=seed)
    finally:
        env.close()


def _oracle(env_name: str, env_kwargs: Mapping[str, Any], seed: int) -> TaskPolicy:
    if env_name in ZONE_VARIANTS:
        if env_kwargs:
            raise PolicyLoadError(f"the ZoneEnv oracle reads the default observation; env kwargs {sorted(env_kwargs)} are not supported")
        return ZoneOracle(variant_params(ZONE_VARIANTS[env_name]), seed=seed)
    if env_name != "toy":
        raise PolicyLoadError(f"the oracle policy solves the toy grid and ZoneEnv ({', '.join(['toy', *ZONE_VARIANTS])}), not {env_name!r}")
    if env_kwargs.get("obs_mode", "symbolic") != "symbolic":
        raise PolicyLoadError("the oracle policy reads symbolic observations (obs_mode: symbolic)")
    return OraclePolicy(size=int(env_kwargs.get("size", 5)), seed=seed)


register_run_loader("ltlx", _load_ltlx)
register_run_loader("ltl2action", _load_ltl2action)
register_run_loader("gcrl-ltl", _load_gcrl)
register_run_loader("protogoal", _load_protogoal)
register_scripted("random", _random)
register_scripted("oracle", _oracle)
