"""Architecture: one-way layers, and exactly one module imports Spot."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ltlx"
# Lower layers never import higher ones. Same-rank packages may not import each other either.
# The order is the data flow: formulas (ltl) → automata → task graphs → envs → replay → learners →
# explorer → baselines built from those parts → `config`, whose schema embeds every layer's
# settings → train/eval → plots → sweep (studies over train/eval/plots) → cli. `config` sits high
# because it names the sections of all the layers below it, yet it stays light: it imports only each layer's torch-free `config.py` (and
# plain-data modules such as envs/catalog.py), which tests/config/test_import_cost.py checks.
RANK = {
    "types": 0, "files": 0, "run_files": 0,
    "ltl": 1, "automaton": 2, "taskgraph": 3, "envs": 4,
    "buffers": 5, "agents": 6, "explorer": 7, "baselines": 8, "config": 9,
    "train": 10, "eval": 10, "plots": 11, "sweep": 12, "cli": 13,
}  # fmt: skip


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


MODULES = sorted(p for p in PACKAGE.rglob("*.py"))


def test_exactly_one_module_imports_spot() -> None:
    importers = [p.relative_to(PACKAGE).as_posix() for p in MODULES if any(n.split(".")[0] == "spot" for n in _imports(p))]
    assert importers == ["ltl/spot_backend.py"]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_imports_point_downwards(path: Path) -> None:
    rel = path.relative_to(PACKAGE)
    layer = rel.parts[0].removesuffix(".py") if len(rel.parts) > 1 or rel.stem != "__init__" else None
    if layer is None or layer not in RANK:
        return
    for name in _imports(path):
        parts = name.split(".")
        if parts[0] != "ltlx" or len(parts) < 2:
            continue
        target = parts[1]
        assert target in RANK, f"{rel} imports unknown layer {name}"
        assert target == layer or RANK[target] < RANK[layer], (
            f"{rel} (layer {layer}) imports {name} (layer {target})"
        )


def test_no_utils_grab_bag() -> None:
    assert not [p for p in MODULES if p.stem in ("utils", "helpers", "misc")]
