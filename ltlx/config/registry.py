"""The YAML experiment registry: every `*.yaml` of the built-in registry (`ltlx/registry/`, shipped
with the package) and of the user's registry (`$LTLX_EXPERIMENTS`, else `./experiments` when it
exists), loaded strictly. A user entry adds to the built-in ones or replaces the one of the same name.

A registry file is a mapping with the keys `experiments` and/or `suites`, each mapping a name to an
entry (the name becomes the entry's `name`). YAML anchors and merge keys (`<<: *base`) may share
settings between entries. `--set a.b=c` overrides are applied to the raw data and re-validated.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlx.config.schema import NAME_PATTERN, EnvConfig, ExperimentConfig, TaskSuite
from ltlx.config.strict import ConfigError, from_mapping
from ltlx.config.yaml_io import load_yaml_text, load_yaml_file

_SECTIONS = {"experiments": ExperimentConfig, "suites": TaskSuite}


BUILTIN_ROOT = Path(__file__).resolve().parents[1] / "registry"
"""The registry that ships inside the package (package data), so every install has it."""


def registry_roots() -> list[Path]:
    """The registries to load, later ones overriding earlier ones: the built-in registry, then
    $LTLX_EXPERIMENTS (which must exist) or else ./experiments when that folder exists."""
    if env := os.environ.get("LTLX_EXPERIMENTS"):
        return [BUILTIN_ROOT, Path(env)]
    cwd = Path.cwd() / "experiments"
    return [BUILTIN_ROOT, cwd] if cwd.is_dir() and cwd.resolve() != BUILTIN_ROOT else [BUILTIN_ROOT]


def source_label(path: Path) -> str:
    """`built-in` for a file of the package's registry, else the file's path."""
    return "built-in" if path.resolve().is_relative_to(BUILTIN_ROOT) else str(path)


@dataclass(frozen=True, slots=True)
class Registry:
    experiments: Mapping[str, ExperimentConfig]
    suites: Mapping[str, TaskSuite]
    raw: Mapping[str, Mapping[str, Any]]
    """Raw YAML of each entry by section/name key ("experiments/zones"), for overrides."""
    sources: Mapping[str, Path]
    """The file each entry came from, by the same key."""

    def experiment(self, name: str, overrides: Iterable[str] = ()) -> ExperimentConfig:
        if name not in self.experiments:
            raise ConfigError(f"unknown experiment {name!r} (known: {', '.join(sorted(self.experiments)) or 'none'})")
        key = f"experiments/{name}"
        overrides = list(overrides)
        if not overrides:
            return self.experiments[name]
        data = apply_overrides(self.raw[key], overrides)
        where = f"{self.sources[key]}: experiments.{name} (with --set)"
        config = from_mapping(ExperimentConfig, {"name": name, **data}, where)
        _check_eval_suite(config, self.suites, where)
        return config

    def suite(self, name: str) -> TaskSuite:
        if name not in self.suites:
            raise ConfigError(f"unknown task suite {name!r} (known: {', '.join(sorted(self.suites)) or 'none'})")
        return self.suites[name]


def _load_yaml(path: Path) -> Any:
    return load_yaml_file(path)


def _registry_files(bases: list[Path]) -> list[tuple[Path, Path]]:
    """(root, file) for every `*.yaml` under each root, roots in order, files sorted."""
    for base in bases:
        if not base.is_dir():
            raise ConfigError(f"experiment registry {base} does not exist (check LTLX_EXPERIMENTS)")
    return [(base, path) for base in bases for path in sorted(base.rglob("*.yaml"))]


def load_registry(root: Path | None = None) -> Registry:
    """Load and validate every entry of every `*.yaml` file (recursively, sorted) of `root` alone,
    or by default of `registry_roots()`, where an entry of a later root replaces one of the same name."""
    bases = registry_roots() if root is None else [root]
    loaded: dict[str, dict[str, Any]] = {section: {} for section in _SECTIONS}
    raw: dict[str, Mapping[str, Any]] = {}
    sources: dict[str, Path] = {}
    origin: dict[str, Path] = {}  # the root each entry came from: duplicates are errors within a root only
    for base, path in _registry_files(bases):
        data = _load_yaml(path)
        if data is None:
            continue
        if not isinstance(data, Mapping):
            raise ConfigError(f"{path}: expected a mapping with keys {', '.join(_SECTIONS)}")
        unknown = sorted(set(data) - set(_SECTIONS))
        if unknown:
            raise ConfigError(f"{path}: unknown top-level key {unknown[0]!r} (allowed: {', '.join(_SECTIONS)})")
        for section, cls in _SECTIONS.items():
            entries = data.get(section) or {}
            if not isinstance(entries, Mapping):
                raise ConfigError(f"{path}: {section}: expected a mapping of name -> entry")
            for name, entry in entries.items():
                key = f"{section}/{name}"
                if origin.get(key) == base:
                    raise ConfigError(f"{path}: {section}.{name} is already defined in {sources[key]}")
                if not NAME_PATTERN.fullmatch(name) or ".." in name:
                    raise ConfigError(
                        f"{path}: {section}.{name!r}: a name is letters, digits, '_', '.' and '-' (no '..'), starting with a letter or digit"
                    )
                if not isinstance(entry, Mapping):
                    raise ConfigError(f"{path}: {section}.{name}: expected a mapping, got {entry!r}")
                if "name" in entry:
                    raise ConfigError(f"{path}: {section}.{name}.name: the name is the mapping key; remove it")
                loaded[section][name] = from_mapping(cls, {"name": str(name), **entry}, f"{path}: {section}.{name}")
                raw[key] = entry
                sources[key] = path
                origin[key] = base
    for name, exp in loaded["experiments"].items():
        _check_eval_suite(exp, loaded["suites"], f"{sources['experiments/' + name]}: experiments.{name}")
    return Registry(experiments=loaded["experiments"], suites=loaded["suites"], raw=raw, sources=sources)


def _check_eval_suite(exp: ExperimentConfig, suites: Mapping[str, TaskSuite], where: str) -> None:
    for k, name in enumerate(exp.eval_suites):
        key = f"{where}.eval_suite" if k == 0 else f"{where}.extra_eval_suites"
        suite = suites.get(name)
        if suite is None:
            raise ConfigError(f"{key}: unknown task suite {name!r} (known: {', '.join(sorted(suites)) or 'none'})")
        if suite.env != exp.env.name:
            raise ConfigError(f"{key}: suite {suite.name!r} is for env {suite.env!r}, the experiment runs {exp.env.name!r}")


def check_env_kwargs(env: EnvConfig, where: str) -> None:
    """Build the env once with `env.kwargs`, so a wrong argument name or value is a ConfigError
    now rather than a traceback inside training. Imports the simulator (MuJoCo for zones), so it
    runs when a run is resolved (train, eval), not when the registry is listed. `history` is
    ltlx's own argument (`ltlx.envs.history`), named for every env and refused by some."""
    import gymnasium

    import ltlx.envs.registry  # noqa: F401 - registers the ltlx ids
    from ltlx.envs.catalog import env_info
    from ltlx.envs.history import history_length, with_history

    spec = gymnasium.spec(env_info(env.name).gym_id)
    creator = gymnasium.envs.registration.load_env_creator(spec.entry_point)
    params = inspect.signature(creator).parameters
    kwargs = dict(env.kwargs)
    if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        accepted = sorted([*(n for n, p in params.items() if p.kind is not inspect.Parameter.VAR_POSITIONAL and n not in spec.kwargs), "history"])
        unknown = sorted(set(kwargs) - set(accepted))
        if unknown:
            raise ConfigError(f"{where}.env.kwargs: {env.name} takes no argument {unknown[0]!r} (accepted: {', '.join(accepted) or 'none'})")
    try:
        history = history_length(kwargs, env.name)
        with_history(gymnasium.make(spec.id, **kwargs), history).close()
    except (TypeError, ValueError, KeyError) as err:
        raise ConfigError(f"{where}.env.kwargs: {err}") from None


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Apply `a.b=value` overrides (value parsed as YAML) to a deep copy of `data`."""
    result = _deep_copy(data)
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE, e.g. seed=3 or env.num_envs=8")
        key, text = item.split("=", 1)
        parts = [p for p in key.strip().split(".") if p]
        if not parts:
            raise ConfigError(f"--set {item!r}: empty key")
        value = load_yaml_text(text, f"--set {item!r}")
        node = result
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"--set {item!r}: {part!r} is not a section")
            node = child
        node[parts[-1]] = value
    return result


def _deep_copy(data: Any) -> Any:
    if isinstance(data, Mapping):
        return {k: _deep_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_deep_copy(v) for v in data]
    return data
