"""The ltlx explorer's training method: explore by hypothesising LTL formulas (§3.2, Figure 1, Algorithms 2–3).

`train_explorer(config, run_dir=...)` runs `Exploration` on the run engine (`ltlx.train.engine`).
Every chunk resets every sub-env from seeds derived from (seed, chunk), refreshes the explorer's
judgements, and gives every sub-env a task: a hypothesis picked from the queue (best first edge of
5) and its `Pursuit`. Every vector step then

1. acts with the low-level policy (exploring) for each sub-env's current edge goal;
2. feeds every reached state to the goal statistics and the state memory;
3. advances each sub-env's automaton on its label; when the edge goal changes (edge done, off
   plan, step budget, task or env end) the goal segment goes into the replay buffer (hindsight
   relabelling happens at sample time) and is credited to the goal statistics;
4. ends a task on acceptance, violation, no plan, or the env's own end (time limit / termination),
   logging it to hypotheses.csv, and starts the next one from the state reached (the env is not
   reset on acceptance or violation; it resets only on its own end);
5. runs `updates_per_step` gradient updates per transition and refreshes plausibility /
   recombination / edge values every `explorer.refresh_every` steps, refitting the LSPI GVFs every
   `explorer.lspi.every`.

metrics.csv and goals.csv get rows every `explorer.log_every` steps; the injected
`evaluator(step, task_policy)` runs at step 0, every `eval_every` steps and at the end. A chunk
ends with every open segment stored as truncated and every running task logged as `interrupted`;
its checkpoint holds everything (replay buffer included), and policy.pt beside it holds what
`load_task_policy` needs.

With `method: protogoal` the same method trains Proto-goal RL: the explorer's goal manager and
learner with the bandit high level of `ltlx.baselines.protogoal.bandit` (one goal per task).
"""

from __future__ import annotations

import functools
import math
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from ltlx.agents.build import LearnerMismatch, make_learner
from ltlx.agents.protocol import Learner
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.schema import ExperimentConfig
from ltlx.envs.catalog import ENVS
from ltlx.envs.vector import make_vector_env
from ltlx.explorer.explorer import ActionSpec, Explorer, HighLevel, Task
from ltlx.explorer.policy import POLICY_NAME, LtlxTaskPolicy, save_policy
from ltlx.explorer.pursuit import Event
from ltlx.explorer.recombination import mastered
from ltlx.ltl.labels import LabelCodec
from ltlx.taskgraph.goals import GoalLayout, goal_reward
from ltlx.train.csv_logs import CsvLogs
from ltlx.train.engine import Cadence, LossMeter, Outcomes, ProgressFn, RunOutcome, UpdateSchedule, run
from ltlx.train.lowlevel import Segment, autoreset_mode, chunk_seeds, exploration_noise, explore_kwargs, final_transition, run_updates
from ltlx.train.seeding import configure_torch, seed_everything

METRICS_NAME = "metrics.csv"
HYPOTHESES_NAME = "hypotheses.csv"
GOALS_NAME = "goals.csv"

Evaluator = Callable[[int, Any], None]
"""evaluator(env_step, task_policy): evaluates the current agent (an `LtlxTaskPolicy`)."""

_SWITCH = frozenset({Event.EDGE_DONE, Event.OFF_PLAN, Event.TIMEOUT})


class ConfigMismatch(ValueError):
    """The config does not fit the environment (e.g. SAC on a Discrete action space)."""


@dataclass
class Components:
    env: VectorEnv[Any, Any, Any]
    agent: Learner
    buffer: SegmentReplayBuffer
    layout: GoalLayout
    actions: ActionSpec
    obs_shape: tuple[int, ...]


def hypothesis_groups(config: ExperimentConfig) -> tuple[tuple[str, ...], ...]:
    """The exclusive groups the explorer's hypotheses compile with (`TaskGraphConfig.exclusive`
    and `exclusive_in_training`): the env's, or none."""
    graph = config.task_graph
    return ENVS[config.env.name].exclusive if graph.exclusive and graph.exclusive_in_training else ()


def build_components(config: ExperimentConfig) -> Components:
    """The vector env, the low-level learner and its replay buffer, as the config says."""
    env = make_vector_env(config.env.name, config.env.num_envs, config.env.kwargs)
    layout = GoalLayout(ENVS[config.env.name].propositions, config.task_graph.goal_space)
    obs_space, act_space = env.single_observation_space, env.single_action_space
    obs_shape = tuple(obs_space.shape or ())
    continuous, info, obs_dim = isinstance(act_space, gym.spaces.Box), ENVS[config.env.name], int(np.prod(obs_shape))
    obs_scale = info.observation_scale(obs_dim) if continuous else None
    distance_spans = info.distance_spans(obs_dim) if continuous else None
    try:
        agent = make_learner(config.agent.algo, obs_space, act_space, layout.dim, sac=config.agent.sac, dqn=config.agent.dqn,
                             device=config.device, obs_scale=obs_scale, distance_spans=distance_spans, env_name=config.env.name,
                             reach_mask=layout.reach_mask, action_spans=info.action_spans or None,
                             proposition_inputs=info.proposition_blocks(config.env.kwargs) or None)  # fmt: skip
    except LearnerMismatch as err:
        raise ConfigMismatch(str(err)) from None
    if isinstance(act_space, gym.spaces.Box):
        if config.explorer.label_count_epsilon > 0:
            raise ConfigMismatch(f"explorer.label_count_epsilon is an ε for discrete actions; {config.env.name} has {act_space}")
        action_dim = int(np.prod(act_space.shape))
        actions, action_shape, action_dtype = ActionSpec.of_learner(agent.spec()), (action_dim,), np.float32
    else:
        if config.agent.action_noise_beta is not None:
            raise ConfigMismatch(f"agent.action_noise_beta is for continuous actions; {config.env.name} has {act_space}")
        actions, action_shape, action_dtype = ActionSpec(num_actions=int(act_space.n)), (), np.int64
    buffer = SegmentReplayBuffer(
        obs_shape=obs_shape, obs_dtype=obs_space.dtype, action_shape=action_shape, action_dtype=action_dtype,
        layout=layout, reward_fn=functools.partial(goal_reward, layout=layout), config=config.agent.replay,
        gamma=agent.config.gamma, next_goal_share=config.agent.sac.next_goal_share if agent.reads_next_goal else 0.0,
    )  # fmt: skip
    return Components(env, agent, buffer, layout, actions, obs_shape)


def high_level_for(method: str) -> tuple[HighLevel | None, Callable[..., Any]]:
    """The explorer's high level and evaluation policy for `method`: ltlx = the explorer's own
    (hypotheses, `LtlxTaskPolicy`); protogoal = Proto-goal RL's bandit over plausible goals, evaluated
    greedily edge by edge (`ltlx.baselines.protogoal`)."""
    if method == "ltlx":
        return None, LtlxTaskPolicy
    if method == "protogoal":
        from ltlx.baselines.protogoal.bandit import ProtoGoalBandit
        from ltlx.baselines.protogoal.policy import ProtoGoalTaskPolicy

        return ProtoGoalBandit(), ProtoGoalTaskPolicy
    raise ConfigMismatch(f"the explorer trains methods ltlx and protogoal, not {method!r}")


@dataclass
class _Clock:
    """Where the explorer's time goes, and when it last refreshed and logged; saved in checkpoints."""

    last_refresh_step: int = 0
    times: dict[str, float] = field(default_factory=lambda: {"env_s": 0.0, "learner_s": 0.0, "other_s": 0.0})
    steps_at_last_row: int = 0
    wall_at_last_row: float = 0.0


class Exploration:
    """The engine method of `train_explorer` (see the module docstring)."""

    log_names = (METRICS_NAME, GOALS_NAME, HYPOTHESES_NAME)

    def __init__(self, config: ExperimentConfig, components: Components, *, run_name: str, evaluator: Evaluator | None) -> None:
        self.config, self.xcfg = config, config.explorer
        self.env, self.agent, self.buffer, self.layout = components.env, components.agent, components.buffer, components.layout
        self.codec = LabelCodec(self.layout.propositions)
        self.mode = autoreset_mode(self.env)
        self.rng = np.random.default_rng([config.seed, 7])
        self.hyp_rows: list[dict[str, Any]] = []
        high_level, self.task_policy = high_level_for(config.method)
        self.explorer = Explorer(
            config=self.xcfg, layout=self.layout, templates=config.task_graph.templates, agent=self.agent,
            actions=components.actions, on_hypothesis=self.hyp_rows.append, high_level=high_level,
            exclusive=hypothesis_groups(config),
        )  # fmt: skip
        self.spec = self.agent.spec()
        self.schedule = UpdateSchedule(config.agent.updates_per_step, config.agent.learning_starts)
        self.losses = LossMeter(self.agent.loss_names)
        self.clock = _Clock()
        self.tasks_ended, self.edges_ended = Outcomes(), Outcomes()
        self.recent: deque[int] = deque(maxlen=100)
        """Outcomes (1 accepted) of the last 100 pursued tasks, for the progress display."""
        self.run_name, self.evaluator = run_name, evaluator
        self.wall_start = time.perf_counter()

    def bind(self, logs: CsvLogs) -> None:
        self.logs = logs
        self.wall_start = time.perf_counter() - self.clock.wall_at_last_row

    # ---- collection ----------------------------------------------------------------------------------

    def begin_chunk(self, chunk: int, step: int) -> None:
        n, explorer = self.env.num_envs, self.explorer
        self.obs, info = self.env.reset(seed=chunk_seeds(self.config.seed, chunk, n))
        self.agent.forget(np.arange(n))
        self.labels = self.codec.matrix(info["label"], n)
        explorer.observe(self.obs, self.labels, None, self.rng)
        explorer.refresh(step)
        self.tasks: list[Task] = [explorer.start_task(i, self.obs[i], self.labels[i], self.rng, step) for i in range(n)]
        self.goals = self.layout.encode_many(t.goal for t in self.tasks)  # type: ignore[misc]
        self.segments = [Segment() for _ in range(n)]
        self.noise = exploration_noise(self.config.agent.action_noise_beta, self.config.agent.action_noise_length, self.env, self.rng)
        self.seg_return = np.zeros(n)
        self.resetting = np.zeros(n, dtype=bool)

    def _start(self, i: int, obs: np.ndarray, label: np.ndarray, step: int) -> None:
        self.agent.forget(np.array([i]))  # a new task, in a new episode or the same one: a new pursuit
        self.tasks[i] = self.explorer.start_task(i, obs, label, self.rng, step)
        self.goals[i] = self.layout.encode(self.tasks[i].goal)  # type: ignore[arg-type]

    def _next_goals(self) -> np.ndarray:
        """Each sub-env's next policy goal (all zeros: none), for a learner that reads one."""
        zeros = np.zeros(self.layout.dim, dtype=np.float32)
        return np.stack([zeros if t.next_policy_goal is None else self.layout.encode(t.next_policy_goal) for t in self.tasks])

    def collect(self, step: int) -> int:
        explorer, layout, c, rng = self.explorer, self.layout, self.clock, self.rng
        n = self.env.num_envs
        tick = time.perf_counter()
        kwargs = explore_kwargs(self.noise)
        if self.agent.reads_next_goal:
            kwargs["next_goal"] = self._next_goals()
        floor = explorer.epsilon_floor(self.labels)
        if floor is not None:
            kwargs["epsilon_floor"] = floor
        actions = self.agent.act(self.obs, self.goals, explore=True, step=step, **kwargs)
        tock = time.perf_counter()
        next_obs, reward, terminated, truncated, info = self.env.step(actions)
        tenv = time.perf_counter()
        c.times["learner_s"] += tock - tick
        c.times["env_s"] += tenv - tock
        done = terminated | truncated
        next_labels = self.codec.matrix(info["label"], n)
        reached_obs, reached_labels = final_transition(self.mode, next_obs, next_labels, done, info, self.codec)

        live = ~self.resetting
        explorer.observe(reached_obs[live], reached_labels[live], self.labels[live], rng)
        stored = 0
        for i in range(n):
            if self.resetting[i]:  # next-step autoreset: this step only reset sub-env i
                self.resetting[i] = False
                explorer.observe(next_obs[i : i + 1], next_labels[i : i + 1], None, rng)
                self._start(i, next_obs[i], next_labels[i], step)
                continue
            stored += 1
            task, pursued = self.tasks[i], self.tasks[i].goal
            self.segments[i].append(self.obs[i], actions[i], reached_obs[i], reached_labels[i], self.labels[i])
            self.seg_return[i] += float(reward[i])
            ps = explorer.advance(task, reached_obs[i], reached_labels[i])
            ended = ps.done or bool(done[i])
            if ended or task.goal != pursued or ps.event in _SWITCH:
                seg_labels = np.stack(self.segments[i].labels)
                self.segments[i].store(self.buffer, layout.encode(pursued), env_terminated=bool(terminated[i]))  # type: ignore[arg-type]
                explorer.tracker.record_pursuit(pursued, seg_labels, self.seg_return[i], start=self.segments[i].start_label)  # type: ignore[arg-type]
                r, _ = goal_reward(seg_labels, np.broadcast_to(layout.encode(pursued), (len(seg_labels), layout.dim)), layout)  # type: ignore[arg-type]
                nz = np.flatnonzero(r)
                self.edges_ended.add(success=bool(len(nz) > 0 and r[nz[0]] > 0))
                self.segments[i], self.seg_return[i] = Segment(), 0.0
            if ended:
                outcome = ps.event.value if ps.done else ("env_terminated" if terminated[i] else "time_limit")
                explorer.end_task(task, i, outcome, step + stored)
                self.tasks_ended.add(success=outcome == Event.ACCEPTED.value, violation=outcome == Event.VIOLATED.value)
                self.recent.append(int(outcome == Event.ACCEPTED.value))
                if done[i] and self.mode is AutoresetMode.NEXT_STEP:
                    self.resetting[i] = True
                    continue
                if done[i]:  # same-step autoreset: next_obs is already the new episode's first state
                    explorer.observe(next_obs[i : i + 1], next_labels[i : i + 1], None, rng)
                self._start(i, next_obs[i], next_labels[i], step + stored)
            elif task.goal != pursued:
                self.goals[i] = layout.encode(task.goal)  # type: ignore[arg-type]
        self.obs, self.labels = next_obs, next_labels
        c.times["other_s"] += time.perf_counter() - tenv
        return stored

    def learn(self, step: int, collected: int) -> None:
        tick = time.perf_counter()
        run_updates(self.agent, self.buffer, self.schedule, self.losses, step=step, collected=collected,
                    batch_size=self.config.agent.batch_size, rng=self.rng)  # fmt: skip
        self.clock.times["learner_s"] += time.perf_counter() - tick
        # plausibility, recombination and edge values; LSPI refits on its own cadence
        if step - self.clock.last_refresh_step >= self.xcfg.refresh_every:
            if self.explorer.lspi_due(step):
                self.explorer.fit_gvfs(step, self.buffer, self.rng)
            self.explorer.refresh(step)
            self.clock.last_refresh_step = step

    def end_chunk(self, step: int) -> None:
        for i in range(self.env.num_envs):
            if len(self.segments[i]) and self.tasks[i].goal is not None:
                self.segments[i].store(self.buffer, self.layout.encode(self.tasks[i].goal), env_terminated=False)  # type: ignore[arg-type]
            if not self.resetting[i]:
                self.explorer.end_task(self.tasks[i], i, "interrupted", step)

    def finish(self, step: int) -> None:
        self.explorer.flush_queue(step)

    # ---- logs and evaluation ------------------------------------------------------------------------

    def _flush_hypotheses(self) -> None:
        for row in self.hyp_rows:
            self.logs.append(HYPOTHESES_NAME, row)
        self.hyp_rows.clear()

    def report(self, step: int, *, log: bool, evaluate: bool) -> None:
        if log:
            self._write_rows(step)
        if evaluate and self.evaluator is not None:
            self.evaluator(step, self.task_policy(self.explorer, env_step=step, seed=self.config.seed, run=self.run_name))

    def _write_rows(self, step: int) -> None:
        self._flush_hypotheses()
        explorer, xcfg, c, tasks, edges = self.explorer, self.xcfg, self.clock, self.tasks_ended, self.edges_ended
        elapsed = time.perf_counter() - self.wall_start
        span = elapsed - c.wall_at_last_row
        row: dict[str, Any] = {
            "step": step,
            "train/tasks": tasks.ended,
            "train/task_success_rate": tasks.success_rate(),
            "train/task_violation_rate": tasks.violation_rate(),
            "train/segments": edges.ended,
            "train/edge_success_rate": edges.success_rate(),
            "explorer/tracked_goals": len(explorer.tracker),
            "explorer/plausible_goals": len(explorer.plausible_goals()),
            "explorer/mastered_goals": len(mastered(explorer.tracker, xcfg.tau_mastered, xcfg.min_attempts)),
            "explorer/hypotheses_sampled": explorer.sampled,
            "explorer/sampling_attempts": explorer.sampler.attempts_total,
            "explorer/queue": len(explorer.queue),
            "explorer/lspi_fit_step": explorer.last_lspi_step,
        }
        row.update(self.losses.means())
        row["time/elapsed_s"] = elapsed
        row["time/steps_per_s"] = (step - c.steps_at_last_row) / span if span > 0 else math.nan
        for k, v in c.times.items():
            row[f"time/{k}"] = v
        for k, v in explorer.timings.items():
            row[f"time/{k}"] = v
        self.logs.append(METRICS_NAME, row)
        verdicts, tr = explorer.verdicts, explorer.tracker
        nov, rew, rate, att = tr.novelty(), tr.mean_reward(), tr.success_rate(), tr.attempts()
        mastered_set = set(mastered(tr, xcfg.tau_mastered, xcfg.min_attempts))
        for k, g in enumerate(tr.goals):
            v = verdicts.get(g)
            self.logs.append(GOALS_NAME, {
                "step": step, "goal": str(g), "recombined": int(tr.recombined[k]), "count": int(tr.counts[k]),
                "novelty": float(nov[k]), "reward": float(rew[k]), "pursuits": int(tr.pursuits[k]),
                "recent_attempts": int(att[k]), "success_rate": float(rate[k]),
                "observed": _flag(v.observed if v else None), "reachable": _flag(v.reachable if v else None),
                "controllable": _flag(v.controllable if v else None), "passive": _flag(v.passive if v else None),
                "plausible": _flag(v.plausible if v else None), "mastered": int(k in mastered_set),
                "reach_value": v.reach_value if v else math.nan, "gap": v.gap if v else math.nan,
            })  # fmt: skip
        c.steps_at_last_row, c.wall_at_last_row = step, elapsed
        self.tasks_ended, self.edges_ended = Outcomes(), Outcomes()
        self.losses.reset()

    def status(self) -> Mapping[str, Any]:
        return {
            "hypothesis": self.tasks[0].hypothesis.formula if getattr(self, "tasks", None) else "-",
            "success": float(np.mean(self.recent)) if self.recent else math.nan,
            "plausible goals": f"{len(self.explorer.plausible_goals())}/{len(self.explorer.tracker)}",
            "hypotheses": self.explorer.sampled,
        }

    # ---- checkpoints -----------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        self._flush_hypotheses()
        return {
            "agent": self.agent.state_dict(),
            "buffer": self.buffer.state_dict(),
            "explorer": self.explorer.state_dict(),
            "method": {
                "clock": asdict(self.clock), "tasks_ended": asdict(self.tasks_ended), "edges_ended": asdict(self.edges_ended),
                "recent": list(self.recent), "losses": self.losses.state_dict(), "updates_owed": self.schedule.owed,
            },  # fmt: skip
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.agent.load_state_dict(state["agent"])
        self.buffer.load_state_dict(state["buffer"])
        self.explorer.load_state_dict(state["explorer"])
        method = state["method"]
        self.clock = _Clock(**method["clock"])
        self.tasks_ended, self.edges_ended = Outcomes(**method["tasks_ended"]), Outcomes(**method["edges_ended"])
        self.recent = deque(method["recent"], maxlen=100)
        self.losses.load_state_dict(method["losses"])
        self.schedule.owed = float(method["updates_owed"])

    def on_checkpoint(self, run_dir: Path, step: int) -> None:
        save_policy(run_dir / POLICY_NAME, self.explorer, spec=self.spec, templates=self.config.task_graph.templates, step=step, seed=self.config.seed)


def explorer_cadence(config: ExperimentConfig) -> Cadence:
    return Cadence(total_steps=config.total_steps, checkpoint_every=config.checkpoint_every,
                   log_every=config.explorer.log_every, eval_every=config.eval_every)  # fmt: skip


def train_explorer(
    config: ExperimentConfig,
    *,
    run_dir: str | Path,
    resume: bool = False,
    progress: ProgressFn | None = None,
    evaluator: Evaluator | None = None,
    stop_after_chunks: int | None = None,
) -> RunOutcome:
    """Train the ltlx explorer (or Proto-goal RL) as `config` says, writing into `run_dir`."""
    run_dir = Path(run_dir)
    configure_torch(config.agent.num_threads)
    seed_everything(config.seed)
    method = Exploration(config, build_components(config), run_name=run_dir.name, evaluator=evaluator)
    return run(method, explorer_cadence(config), run_dir=run_dir, resume=resume, progress=progress,
               stop_after_chunks=stop_after_chunks, map_location=method.agent.device)  # fmt: skip


def _flag(v: bool | None) -> int | float:
    return math.nan if v is None else int(v)


def run_policy_episodes(
    env: VectorEnv[Any, Any, Any],
    policy: LtlxTaskPolicy,
    compiled: list[Any],
    *,
    propositions: tuple[str, ...],
    seeds: list[int],
    max_steps: int,
) -> list[str]:
    """One episode per compiled formula (layout `seeds[k]`) with `policy`, through its TaskPolicy
    interface; returns each outcome: accepted, violated, no_plan, or timeout (env end or max_steps).
    A small check for tests and benchmarks; `ltlx eval` is the full evaluation."""
    outcomes: list[str] = []
    n, codec = env.num_envs, LabelCodec(propositions)
    for start in range(0, len(compiled), n):
        batch = compiled[start : start + n]
        obs, info = env.reset(seed=[seeds[(start + k) % len(seeds)] for k in range(n)])
        labels = codec.matrix(info["label"], n)
        for k, c in enumerate(batch):
            policy.reset(k, c, obs[k], labels[k])
        result = ["timeout"] * len(batch)
        active = np.arange(n) < len(batch)
        ending = np.zeros(n, dtype=bool)
        for t in range(max_steps + 1):
            actions = policy.act(obs, labels)  # reads the label of the state each sub-env is in
            for k in np.flatnonzero(active):
                if policy.last[k].done:
                    result[k] = policy.last[k].event.value
                    active[k] = False
            active &= ~ending  # the env ended at the state just read
            if not active.any() or t == max_steps:
                break
            obs, _, terminated, truncated, info = env.step(actions)
            labels = codec.matrix(info["label"], n)
            ending = terminated | truncated
        outcomes += result
    return outcomes
