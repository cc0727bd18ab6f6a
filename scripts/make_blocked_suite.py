"""Generate the `blocked` ZoneEnv suite into ltlx/registry/suites/zones_blocked.yaml.

    python3 scripts/make_blocked_suite.py --seed 20261224

`blocked` measures one competence: reaching a zone when a forbidden zone lies on the straight
line to it. Each task is `!a U b` (a and b distinct colours of J, R, W, Y) on a layout where the
segment from the robot's start to the centre of the nearest b zone runs through an a zone
(`zone_on_the_line`: within 0.2 m of its centre, between 20 % and 80 % of the way), and is at
least `MIN_LENGTH` long, while the other b zone is at least `OTHER_TARGET_MARGIN` farther away. Driving straight at the target therefore breaks the task; a detour of a few tenths of a
metre keeps it. The avoidance suite's tasks put a forbidden zone on the way now and then; here
every task does.

Candidates are drawn from one `random.Random(seed)` (colours, then a layout seed) and kept if the
layout, read from the env itself (`ZoneVectorEnv.reset(seed=...)`, the layout an evaluation gets),
is blocked as above. The YAML is written atomically (scripts/make_zone_suites.py's helpers).
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from make_zone_suites import GAMMA, SEED_RANGE, ZONE_PROPS, ap, generator_main, render_suites_yaml  # noqa: E402

from ltlx.envs.zones.layout import zone_on_the_line  # noqa: E402

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "ltlx" / "registry" / "suites" / "zones_blocked.yaml"
SIZE = 100
MIN_LENGTH = 1.5
"""m: the straight line from the start to the target zone's centre."""
OTHER_TARGET_MARGIN = 1.0
"""m: how much farther the other zone of the target colour is than the blocked one."""


def blocking(robot: np.ndarray, zones: dict[str, list[list[float]]], forbidden: str, target: str) -> bool:
    """Whether the layout blocks `!forbidden U target` as the module docstring says."""
    targets = np.asarray(zones[target], dtype=float)
    distances = np.linalg.norm(targets - robot, axis=1)
    near, far = np.argsort(distances)[:2]
    if distances[near] < MIN_LENGTH or distances[far] - distances[near] < OTHER_TARGET_MARGIN:
        return False
    return zone_on_the_line(robot, targets[near], np.asarray(zones[forbidden], dtype=float))


def build_suites(seed: int) -> dict:
    from ltlx.envs.vector import make_vector_env

    rng = random.Random(seed)
    env = make_vector_env("zones", 1)
    tasks: list[dict] = []
    try:
        while len(tasks) < SIZE:
            forbidden, target = rng.sample(ZONE_PROPS, 2)
            layout_seed = rng.randrange(SEED_RANGE)
            env.reset(seed=[layout_seed])
            layout = env.layout(0)
            if blocking(np.asarray(layout["robot_pos"], dtype=float), layout["zones"], forbidden, target):
                name = f"blocked-{len(tasks):03d}"
                tasks.append({"name": name, "formula": f"!{ap(forbidden)} U {ap(target)}", "layout_seed": layout_seed})
    finally:
        env.close()
    return {
        "blocked": {
            "description": "!a U b where a zone of a lies on the straight line to the nearest b zone: reaching past "
            "a forbidden zone; 100 fixed pairs (evaluate with --episodes 1: repeats draw other layouts).",
            "env": "zones",
            "gamma": GAMMA,
            "generator": f"python3 scripts/make_blocked_suite.py --seed {seed}",
            "tasks": tasks,
        }
    }


def render_yaml(seed: int) -> str:
    return render_suites_yaml(
        build_suites(seed), script="make_blocked_suite.py", seed=seed,
        what="A ZoneEnv suite of avoidance tasks with the forbidden zone on the way.",
    )  # fmt: skip


def main() -> None:
    generator_main(__doc__.splitlines()[0], render_yaml, DEFAULT_OUT, "seed of the colour and layout-seed draws")


if __name__ == "__main__":
    main()
