"""Pictures of ZoneEnv evaluation episodes: the layout from above and the path the robot drove.

`ZonePathPictures` is an `EpisodeObserver` for `evaluate_suite` (`ltlx eval --draw DIR`). For
every episode it keeps the robot's position after each step and, where the policy says what it
pursues (`current_goal(i)`: ltlx, Proto-goal RL, the oracle), the goal of each step;
when the episode is scored it draws the path in one colour per goal, with the task and the outcome
in the title, and writes `DIR/TASK-epNNNN-OUTCOME.png` (atomically, so a killed evaluation leaves
whole pictures only). By default only episodes that did not succeed are drawn: those are the ones
to look at (a violation's cross marks where the forbidden zone was entered).

The outcome in the file name is `success`, `violation` or `timeout`; infinite-horizon episodes
(scored by accepting visits) are `visitsN` or `sink`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ltlx.eval.results_csv import EpisodeRow
from ltlx.files import atomic_path

__all__ = ["ZonePathPictures", "can_draw", "episode_outcome"]


def episode_outcome(row: EpisodeRow) -> str:
    """success, violation or timeout; for infinite-horizon rows sink or visitsN."""
    if row.accepting_visits is not None:
        return "sink" if row.rejecting_sink else f"visits{row.accepting_visits}"
    return "success" if row.success else "violation" if row.violation else "timeout"


@dataclass
class _Trace:
    episode: int
    formula: str
    layout: dict[str, Any]
    points: list[np.ndarray]
    goals: list[str] = field(default_factory=list)
    """The goal of the step from points[k] to points[k + 1] ("" where the policy names none)."""

    def legs(self) -> list[tuple[str, np.ndarray]]:
        """The path cut where the goal changes; each piece starts where the one before ended."""
        path = np.asarray(self.points, dtype=float)
        pieces: list[tuple[str, np.ndarray]] = []
        start = 0
        for k in range(1, len(self.goals) + 1):
            if k == len(self.goals) or self.goals[k] != self.goals[start]:
                pieces.append((self.goals[start] or "(no goal)", path[start : k + 1]))
                start = k
        return pieces or [("(no step)", path[:1])]


class ZonePathPictures:
    """Draw each ZoneEnv evaluation episode's path (module docstring); `every=False` draws only the
    episodes that did not succeed. `written` lists the files, in the order they were written."""

    def __init__(self, folder: str | Path, policy: Any, *, every: bool = False, dpi: int = 80) -> None:
        self.folder = Path(folder)
        self.policy = policy
        self.every = every
        self.dpi = dpi
        self.written: list[Path] = []
        self._traces: dict[int, _Trace] = {}
        self._params: Any = None
        self._goal_of = getattr(policy, "current_goal", None)

    def began(self, i: int, episode: int, formula: str, env: Any) -> None:
        self._params = env.params
        self._traces[i] = _Trace(episode, formula, env.layout(i), [env.robot_pos[i]])

    def stepped(self, env: Any) -> None:
        positions = env.robot_pos
        for i, trace in self._traces.items():
            goal = self._goal_of(i) if self._goal_of is not None else None
            trace.goals.append("" if goal is None else str(goal))
            trace.points.append(positions[i])

    def ended(self, i: int, row: EpisodeRow) -> None:
        trace = self._traces.pop(i)
        if row.success and not self.every:
            return
        from ltlx.envs.zones.drawing import draw_layout, figure_png

        outcome = episode_outcome(row)
        title = f"{trace.formula}\n{row.task} · layout {row.layout_seed} · {outcome} after {row.steps} steps"
        figure = draw_layout(trace.layout, variant=self._params, legs=trace.legs(), title=title)
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{_file_safe(row.task)}-ep{row.episode:04d}-{outcome}.png"
        with atomic_path(path) as tmp:
            Path(tmp).write_bytes(figure_png(figure, dpi=self.dpi))
        self.written.append(path)


def _file_safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


ZONE_VECTOR_ENV = "ltlx.envs.zones.vector:ZoneVectorEnv"


def can_draw(env_name: str) -> bool:
    """Whether the episodes of env `env_name` (catalog name or gymnasium id) can be drawn: the
    ZoneEnv variants, whose vector env reports the robot's position and each sub-env's layout."""
    import gymnasium as gym

    from ltlx.envs.vector import gym_id_of

    try:
        return gym.spec(gym_id_of(env_name)).vector_entry_point == ZONE_VECTOR_ENV
    except gym.error.Error:
        return False
