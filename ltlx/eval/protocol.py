"""The contract between `ltlx eval` and any trained (or scripted) method: `TaskPolicy`.

A task policy solves LTL tasks in the sub-environments of one vector env. `evaluate_suite` owns
the env and the scoring; the policy only chooses actions:

1. When sub-env i starts an episode, eval calls `reset(i, compiled, obs_i, label_i)` with the
   task's compiled formula (automaton + task graph in the goal space eval was given), the first
   observation of sub-env i and its label. The policy keeps whatever per-sub-env state it needs,
   e.g. its own `ltlx.explorer.pursuit.Pursuit` weighted with its learned values, and must read
   `label_i` itself (the first state's label counts: LTL is evaluated on s0 s1 ...).
2. Every step, eval calls `act(obs, labels)` with the observations of *all* N sub-envs and their
   labels of the state just reached, and steps the env with the returned actions (one row per
   sub-env, in the env's action format: (N,) ints for Discrete, (N, d) floats for Box).
   Rows of sub-envs whose episode has ended (and that have no next episode yet, or none at all)
   are ignored, but must still be valid actions; a policy must not fail on them.
3. The policy never decides success: eval advances its own automaton on `info["label"]`.

Labels are bool arrays over the env's sorted propositions (`ltlx.envs.catalog`): `label_i`
(P,) and `labels` (N, P).

Metadata attributes (they fill the CSV's run, method, seed and env_step columns): `method`
("ltlx", "random", "oracle", a baseline's name), `env_step` (env steps of the checkpoint),
`seed` (the run's training seed), `run` (the run folder's name).

A policy with randomness of its own also implements `SeedablePolicy.seed_eval(seed)`; eval calls
it once before the first episode, which makes an evaluation reproducible for a fixed seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from ltlx.taskgraph.compile import CompiledFormula

if TYPE_CHECKING:
    from ltlx.eval.results_csv import EpisodeRow

__all__ = ["EpisodeObserver", "SeedablePolicy", "TaskPolicy"]


@runtime_checkable
class TaskPolicy(Protocol):
    """A method evaluated on LTL tasks over a vector env (see the module docstring)."""

    method: str
    """Method name: ltlx, random, oracle, protogoal, gcrl-ltl, ltl2action."""
    env_step: int
    """Env steps of training behind this policy (0 for scripted policies)."""
    seed: int
    """The training seed of the run (for scripted policies, their own seed)."""
    run: str
    """The run folder's name (for scripted policies, the method name)."""

    def reset(self, i: int, compiled: CompiledFormula, obs_i: np.ndarray, label_i: np.ndarray) -> None:
        """Start the task `compiled` in sub-env i, whose first observation and label are given."""
        ...

    def act(self, obs: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Actions for all N sub-envs, given their observations (N, ...) and labels (N, P) bool."""
        ...


@runtime_checkable
class SeedablePolicy(Protocol):
    """A policy with its own randomness (sampling, exploration noise)."""

    def seed_eval(self, seed: int) -> None:
        """Reseed every random generator the policy's `act` uses."""
        ...


class EpisodeObserver(Protocol):
    """Watches an evaluation's episodes as they run (e.g. to draw the paths driven), without
    taking part in them: `evaluate_suite` calls it with the vector env it steps."""

    def began(self, i: int, episode: int, formula: str, env: Any) -> None:
        """Sub-env i has just been reset into episode `episode` of the task `formula`."""
        ...

    def stepped(self, env: Any) -> None:
        """Every sub-env has taken one step (before the step's episodes are scored)."""
        ...

    def ended(self, i: int, row: EpisodeRow) -> None:
        """Sub-env i's episode is scored as `row` (the env still shows its last state)."""
        ...
