"""Loading the experiment registry pulls in no learner, simulator, Spot, dataframe or plotting library.

The registry's schema embeds every layer's settings; those live in torch-free `config` modules so
that validating YAML (and every `ltlx ... --help`) stays fast. Checked in a fresh interpreter,
since this test process has long imported everything.
"""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("torch", "spot", "gymnasium", "mujoco", "minigrid", "pandas", "matplotlib", "numpy", "networkx")

PROBE = f"""
import json, sys
from ltlx.config.registry import load_registry
import ltlx.config.run_dir, ltlx.config.schema, ltlx.config.strict
import ltlx.agents.config, ltlx.buffers.config, ltlx.explorer.config
import ltlx.baselines.gcrl.config, ltlx.baselines.ltl2action.config
registry = load_registry()
print(json.dumps({{
    "experiments": len(registry.experiments),
    "suites": len(registry.suites),
    "heavy": sorted(m for m in sys.modules if m.split(".")[0] in {HEAVY!r}),
}}))
"""


def test_loading_the_whole_registry_imports_no_heavy_library() -> None:
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["experiments"] > 0 and report["suites"] > 0  # the built-in registry really was validated
    assert report["heavy"] == []
