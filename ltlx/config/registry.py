"""The YAML experiment registry: every `*.yaml` of the built-in registry (`ltlx/registry/`, shipped
with the package) and of the user's registry (`$LTLX_EXPERIMENTS`, else `./experiments` when it
exists), loaded strictly. A user entry adds to the built-in ones or replaces the one of the same name.

A registry file is a mapping with the keys `experiments` and/or `suites`, each mapping a name to an
entry (the name becomes the entry's `name`). YAML anchors and merge keys (`<<: *base`) may share
settings between entries. `--set a.b=c` overrides are applied to the raw data and re-validated.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ltlx.config.schema import ExperimentConfig, TaskSuite
from ltlx.config.strict import ConfigError, from_mapping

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
        return from_mapping(ExperimentConfig, {"name": name, **data}, f"{self.sources[key]}: experiments.{name} (with --set)")

    def suite(self, name: str) -> TaskSuite:
        if name not in self.suites:
            raise ConfigError(f"unknown task suite {name!r} (known: {', '.join(sorted(self.suites)) or 'none'})")
        return self.suites[name]


def _load_yaml(path: Path) -> Any:
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{where}: invalid YAML: {problem}") from None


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
                if not isinstance(entry, Mapping):
                    raise ConfigError(f"{path}: {section}.{name}: expected a mapping, got {entry!r}")
                if "name" in entry:
                    raise ConfigError(f"{path}: {section}.{name}.name: the name is the mapping key; remove it")
                loaded[section][name] = from_mapping(cls, {"name": str(name), **entry}, f"{path}: {section}.{name}")
                raw[key] = entry
                sources[key] = path
                origin[key] = base
    for name, exp in loaded["experiments"].items():
        suite = loaded["suites"].get(exp.eval_suite) if exp.eval_suite else None
        where = f"{sources['experiments/' + name]}: experiments.{name}.eval_suite"
        if exp.eval_suite and suite is None:
            raise ConfigError(f"{where}: unknown task suite {exp.eval_suite!r} (known: {', '.join(sorted(loaded['suites'])) or 'none'})")
        if suite is not None and suite.env != exp.env.name:
            raise ConfigError(f"{where}: suite {suite.name!r} is for env {suite.env!r}, the experiment runs {exp.env.name!r}")
    return Registry(experiments=loaded["experiments"], suites=loaded["suites"], raw=raw, sources=sources)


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
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ConfigError(f"--set {item!r}: the value is not valid YAML") from None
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
