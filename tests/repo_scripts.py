"""Loads the repository's standalone scripts (benchmarks/, scripts/) as modules, so tests can call
their functions; they are not part of the `ltlx` package."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def load_script(relative: str) -> ModuleType:
    """The module of ROOT/relative (e.g. "benchmarks/hypothesis_time.py"), registered in sys.modules
    under a name of its own so that its dataclasses can look their module up."""
    path = ROOT / relative
    name = "repo_script_" + Path(relative).with_suffix("").as_posix().replace("/", "_").replace("-", "_")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None, path
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
