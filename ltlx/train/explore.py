"""The ltlx training loop: explore by hypothesising LTL formulas (§3.2, Figure 1, Algorithms 2–3).

`train_explorer(config, run_dir=...)` reads top to bottom. For each chunk of `checkpoint_every`
env steps it resets every sub-env from seeds derived from (seed, chunk), refreshes the explorer's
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
5. runs `updates_per_step` gradient updates per transition, refreshes plausibility / recombination
   / edge values every `explorer.refresh_every` steps and refits the LSPI GVFs every
   `explorer.lspi.every`, writes metrics.csv and goals.csv rows every `explorer.log_every` steps,
   and calls the injected `evaluator(step, task_policy)` at step 0, every `eval_every` steps and at the end.

Chunks end with every open segment stored as truncated, every running task logged as
`interrupted`, then an atomic checkpoint (checkpoint.pt: everything, replay buffer included;
policy.pt: what `load_task_policy` needs). Since each chunk starts from a seeded reset, resuming
from chunk k repeats the uninterrupted run exactly (CSV rows written after the checkpoint are
dropped and rewritten).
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

import ltlx.envs  # noqa: F401  (registers the env ids)
from ltlx.agents.dqn import DQNConfig, make_dqn
from ltlx.agents.sac import make_sac
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.config.schema import ExperimentConfig
from ltlx.envs.catalog import ENVS
from ltlx.explorer.explorer import ActionSpec, Explorer, HighLevel, Task
from ltlx.explorer.policy import POLICY_NAME, LtlxTaskPolicy, agent_spec, save_policy
from ltlx.explorer.pursuit import Event
from ltlx.explorer.recombination import mastered
from ltlx.taskgraph.goals import GoalLayout, goal_reward
from ltlx.train.checkpoint import load_checkpoint, save_checkpoint
from ltlx.train.lowlevel import (
    CsvLog,
    Segment,
    autoreset_mode,
    chunk_seeds,
    exploration_noise,
    explore_kwargs,
    final_transition,
    read_labels,
)
from ltlx.train.seeding import configure_torch, restore_rng_state, rng_state, seed_everything

CHECKPOINT_NAME = "checkpoint.pt"
METRICS_NAME = "metrics.csv"
HYPOTHESES_NAME = "hypotheses.csv"
GOALS_NAME = "goals.csv"

ExploreProgressFn = Callable[[int, Mapping[str, Any]], None]
"""Called after every vector step with (env steps so far, a status dict: total, sps, hypothesis,
recent_success, plausible_goals, tracked_goals, hypotheses_sampled, last_row)."""
Evaluator = Callable[[int, Any], None]
"""evaluator(env_step, task_policy): evaluates the current agent (an `LtlxTaskPolicy`)."""

_SWITCH = frozenset({Event.EDGE_DONE, Event.OFF_PLAN, Event.TIMEOUT})


@dataclass(frozen=True, slots=True)
class ExploreResult:
    steps: int
    run_dir: Path
    last_row: Mapping[str, Any]
    finished: bool
    """False when the run stopped early (stop_after_chunks)."""


class ConfigMismatch(ValueError):
    """The config does not fit the environment (e.g. SAC on a Discrete action space)."""


@dataclass
class Components:
    env: VectorEnv[Any, Any, Any]
    agent: Any
    buffer: SegmentReplayBuffer
    layout: GoalLayout
    actions: ActionSpec
    obs_shape: tuple[int, ...]


def make_env(config: ExperimentConfig) -> VectorEnv[Any, Any, Any]:
    info = ENVS[config.env.name]
    return gym.make_vec(info.gym_id, num_envs=config.env.num_envs, **dict(config.env.kwargs))


def build_components(config: ExperimentConfig) -> Components:
    """The vector env, the low-level learner and its replay buffer, as the config says."""
    env = make_env(config)
    layout = GoalLayout(ENVS[config.env.name].propositions, config.task_graph.goal_space)
    obs_space, act_space = env.single_observation_space, env.single_action_space
    obs_shape = tuple(obs_space.shape or ())
    algo = config.agent.algo
    if algo == "auto":
        algo = "sac" if isinstance(act_space, gym.spaces.Box) else "dqn"
    if algo == "sac":
        if not isinstance(act_space, gym.spaces.Box):
            raise ConfigMismatch(f"agent.algo sac needs a Box action space; {config.env.name} has {act_space}")
        action_dim = int(np.prod(act_space.shape))
        obs_dim = int(np.prod(obs_shape))
        obs_scale = ENVS[config.env.name].observation_scale(obs_dim)
        agent = make_sac(obs_dim, layout.dim, action_dim, config.agent.sac, device=config.device, obs_scale=obs_scale)
        actions, action_shape, action_dtype = ActionSpec(box_dim=action_dim), (action_dim,), np.float32
    else:
        if not isinstance(act_space, gym.spaces.Discrete):
            raise ConfigMismatch(f"agent.algo dqn needs a Discrete action space; {config.env.name} has {act_space}")
        dqn_cfg: DQNConfig = config.agent.dqn
        if dqn_cfg.encoder == "cnn" and len(obs_shape) != 3:
            raise ConfigMismatch(f"agent.dqn.encoder 'cnn' needs H × W × C observations, got shape {obs_shape}; use flat")
        agent = make_dqn(obs_shape, layout.dim, int(act_space.n), dqn_cfg, device=config.device)
        actions, action_shape, action_dtype = ActionSpec(num_actions=int(act_space.n)), (), np.int64
        if config.agent.action_noise_beta is not None:
            raise ConfigMismatch(f"agent.action_noise_beta is for continuous actions; {config.env.name} has {act_space}")
    buffer = SegmentReplayBuffer(
        obs_shape=obs_shape, obs_dtype=obs_space.dtype, action_shape=action_shape, action_dtype=action_dtype,
        layout=layout, reward_fn=functools.partial(goal_reward, layout=layout), config=config.agent.replay,
        gamma=agent.config.gamma,
    )  # fmt: skip
    return Components(env, agent, buffer, layout, actions, obs_shape)


@dataclass
class _LoopState:
    step: int = 0
    chunk: int = 0
    metric_rows: int = 0
    goal_rows: int = 0
    hyp_rows: int = 0
    updates_owed: float = 0.0
    last_log_step: int = -1
    last_eval_step: int = -1
    last_refresh_step: int = 0
    times: dict[str, float] = field(default_factory=lambda: {"env_s": 0.0, "learner_s": 0.0, "other_s": 0.0})
    steps_at_last_row: int = 0
    wall_at_last_row: float = 0.0
    tasks: int = 0
    accepted: int = 0
    violated: int = 0
    segments: int = 0
    segment_successes: int = 0
    loss_sums: dict[str, float] = field(default_factory=dict)
    loss_count: int = 0
    recent: list[int] = field(default_factory=list)
    """Outcomes (1 accepted) of the last 100 pursued tasks, for the progress display."""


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
    raise ConfigMismatch(f"train_explorer runs methods ltlx and protogoal, not {method!r}")


def train_explorer(
    config: ExperimentConfig,
    *,
    run_dir: str | Path,
    resume: bool = False,
    progress: ExploreProgressFn | None = None,
    evaluator: Evaluator | None = None,
    stop_after_chunks: int | None = None,
) -> ExploreResult:
    """Train the ltlx explorer as `config` says, writing into `run_dir` (see the module docstring).
    With `method: protogoal` the same loop trains Proto-goal RL: the explorer's goal manager and
    learner with the bandit high level of `ltlx.baselines.protogoal.bandit` (one goal per task)."""
    cfg, xcfg = config, config.explorer
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    configure_torch(cfg.agent.num_threads)
    seed_everything(cfg.seed)
    comp = build_components(cfg)
    venv, agent, buffer, layout = comp.env, comp.agent, comp.buffer, comp.layout
    props, num_envs, mode = layout.propositions, venv.num_envs, autoreset_mode(venv)
    rng = np.random.default_rng([cfg.seed, 7])
    state = _LoopState()
    hyp_rows: list[dict[str, Any]] = []
    high_level, task_policy = high_level_for(cfg.method)
    explorer = Explorer(
        config=xcfg, layout=layout, templates=cfg.task_graph.templates, agent=agent, actions=comp.actions,
        on_hypothesis=hyp_rows.append, high_level=high_level,
    )  # fmt: skip
    spec = agent_spec(agent, comp.obs_shape, layout.dim)

    ckpt_path = run_dir / CHECKPOINT_NAME
    if resume and ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, map_location=agent.device)
        agent.load_state_dict(ckpt["agent"])
        buffer.load_state_dict(ckpt["buffer"])
        explorer.load_state_dict(ckpt["explorer"])
        restore_rng_state(ckpt["rng"], rng)
        state = _LoopState(**ckpt["loop"])
    metrics = CsvLog(run_dir / METRICS_NAME, keep_rows=state.metric_rows)
    goals_log = CsvLog(run_dir / GOALS_NAME, keep_rows=state.goal_rows)
    hyp_log = CsvLog(run_dir / HYPOTHESES_NAME, keep_rows=state.hyp_rows)
    wall_start = time.perf_counter() - state.wall_at_last_row
    last_row: dict[str, Any] = {}

    def flush_hypotheses() -> None:
        for row in hyp_rows:
            hyp_log.append(row)
            state.hyp_rows += 1
        hyp_rows.clear()

    def write_rows() -> None:
        nonlocal last_row
        flush_hypotheses()
        elapsed = time.perf_counter() - wall_start
        steps = state.step - state.steps_at_last_row
        span = elapsed - state.wall_at_last_row
        row: dict[str, Any] = {
            "step": state.step,
            "train/tasks": state.tasks,
            "train/task_success_rate": state.accepted / state.tasks if state.tasks else math.nan,
            "train/task_violation_rate": state.violated / state.tasks if state.tasks else math.nan,
            "train/segments": state.segments,
            "train/edge_success_rate": state.segment_successes / state.segments if state.segments else math.nan,
            "explorer/tracked_goals": len(explorer.tracker),
            "explorer/plausible_goals": len(explorer.plausible_goals()),
            "explorer/mastered_goals": len(mastered(explorer.tracker, xcfg.tau_mastered, xcfg.min_attempts)),
            "explorer/hypotheses_sampled": explorer.sampled,
            "explorer/sampling_attempts": explorer.sampler.attempts_total,
            "explorer/queue": len(explorer.queue),
            "explorer/lspi_fit_step": explorer.last_lspi_step,
        }
        for k in agent.loss_names:
            row[k] = state.loss_sums.get(k, 0.0) / state.loss_count if state.loss_count else math.nan
        row["time/elapsed_s"] = elapsed
        row["time/steps_per_s"] = steps / span if span > 0 else math.nan
        for k, v in state.times.items():
            row[f"time/{k}"] = v
        for k, v in explorer.timings.items():
            row[f"time/{k}"] = v
        metrics.append(row)
        state.metric_rows += 1
        verdicts = explorer.verdicts
        tr = explorer.tracker
        nov, rew, rate, att = tr.novelty(), tr.mean_reward(), tr.success_rate(), tr.attempts()
        mastered_set = set(mastered(tr, xcfg.tau_mastered, xcfg.min_attempts))
        for k, g in enumerate(tr.goals):
            v = verdicts.get(g)
            goals_log.append({
                "step": state.step, "goal": str(g), "recombined": int(tr.recombined[k]), "count": int(tr.counts[k]),
                "novelty": float(nov[k]), "reward": float(rew[k]), "pursuits": int(tr.pursuits[k]),
                "recent_attempts": int(att[k]), "success_rate": float(rate[k]),
                "observed": _flag(v.observed if v else None), "reachable": _flag(v.reachable if v else None),
                "controllable": _flag(v.controllable if v else None), "passive": _flag(v.passive if v else None),
                "plausible": _flag(v.plausible if v else None), "mastered": int(k in mastered_set),
                "reach_value": v.reach_value if v else math.nan, "gap": v.gap if v else math.nan,
            })  # fmt: skip
            state.goal_rows += 1
        state.last_log_step = state.step
        state.steps_at_last_row, state.wall_at_last_row = state.step, elapsed
        state.tasks = state.accepted = state.violated = state.segments = state.segment_successes = 0
        state.loss_sums, state.loss_count = {}, 0
        last_row = row

    def checkpoint() -> None:
        flush_hypotheses()
        payload = {
            "agent": agent.state_dict(),
            "buffer": buffer.state_dict(),
            "explorer": explorer.state_dict(),
            "rng": rng_state(rng),
            "loop": asdict(state),
        }
        save_checkpoint(ckpt_path, payload)
        save_policy(run_dir / POLICY_NAME, explorer, spec=spec, templates=cfg.task_graph.templates, step=state.step, seed=cfg.seed)

    def evaluate() -> None:
        if evaluator is not None:
            evaluator(state.step, task_policy(explorer, env_step=state.step, seed=cfg.seed, run=run_dir.name))
        state.last_eval_step = state.step

    if state.metric_rows == 0:  # the untrained agent, at step 0
        write_rows()
        evaluate()
    chunks_run = 0
    recent: deque[int] = deque(state.recent, maxlen=100)

    while state.step < cfg.total_steps:
        chunk_end = min((state.chunk + 1) * cfg.checkpoint_every, cfg.total_steps)
        obs, info = venv.reset(seed=chunk_seeds(cfg.seed, state.chunk, num_envs))
        labels = read_labels(info["label"], props, num_envs)
        explorer.observe(obs, labels, None, rng)
        explorer.refresh(state.step)
        tasks: list[Task] = [explorer.start_task(i, obs[i], labels[i], rng, state.step) for i in range(num_envs)]
        goals = layout.encode_many(t.goal for t in tasks)  # type: ignore[misc]
        segments = [Segment() for _ in range(num_envs)]
        noise = exploration_noise(cfg.agent.action_noise_beta, cfg.agent.action_noise_length, venv, rng)
        seg_return = np.zeros(num_envs)
        resetting = np.zeros(num_envs, dtype=bool)

        while state.step < chunk_end:
            tick = time.perf_counter()
            actions = agent.act(obs, goals, explore=True, step=state.step, **explore_kwargs(noise))
            tock = time.perf_counter()
            next_obs, reward, terminated, truncated, info = venv.step(actions)
            tenv = time.perf_counter()
            state.times["learner_s"] += tock - tick
            state.times["env_s"] += tenv - tock
            done = terminated | truncated
            next_labels = read_labels(info["label"], props, num_envs)
            reached_obs, reached_labels = final_transition(mode, next_obs, next_labels, done, info, props)

            live = ~resetting
            explorer.observe(reached_obs[live], reached_labels[live], labels[live], rng)
            stored = 0
            for i in range(num_envs):
                if resetting[i]:  # next-step autoreset: this step only reset sub-env i
                    resetting[i] = False
                    explorer.observe(next_obs[i : i + 1], next_labels[i : i + 1], None, rng)
                    tasks[i] = explorer.start_task(i, next_obs[i], next_labels[i], rng, state.step)
                    goals[i] = layout.encode(tasks[i].goal)  # type: ignore[arg-type]
                    continue
                stored += 1
                task, pursued = tasks[i], tasks[i].goal
                segments[i].append(obs[i], actions[i], reached_obs[i], reached_labels[i], labels[i])
                seg_return[i] += float(reward[i])
                ps = explorer.advance(task, reached_obs[i], reached_labels[i])
                ended = ps.done or bool(done[i])
                if ended or task.goal != pursued or ps.event in _SWITCH:
                    seg_labels = np.stack(segments[i].labels)
                    segments[i].store(buffer, layout.encode(pursued), env_terminated=bool(terminated[i]))  # type: ignore[arg-type]
                    explorer.tracker.record_pursuit(pursued, seg_labels, seg_return[i])  # type: ignore[arg-type]
                    r, _ = goal_reward(seg_labels, np.broadcast_to(layout.encode(pursued), (len(seg_labels), layout.dim)), layout)  # type: ignore[arg-type]
                    nz = np.flatnonzero(r)
                    state.segments += 1
                    state.segment_successes += int(len(nz) > 0 and r[nz[0]] > 0)
                    segments[i], seg_return[i] = Segment(), 0.0
                if ended:
                    outcome = ps.event.value if ps.done else ("env_terminated" if terminated[i] else "time_limit")
                    explorer.end_task(task, i, outcome, state.step + stored)
                    state.tasks += 1
                    state.accepted += int(outcome == Event.ACCEPTED.value)
                    state.violated += int(outcome == Event.VIOLATED.value)
                    recent.append(int(outcome == Event.ACCEPTED.value))
                    if done[i] and mode is AutoresetMode.NEXT_STEP:
                        resetting[i] = True
                        continue
                    if done[i]:  # same-step autoreset: next_obs is already the new episode's first state
                        explorer.observe(next_obs[i : i + 1], next_labels[i : i + 1], None, rng)
                    tasks[i] = explorer.start_task(i, next_obs[i], next_labels[i], rng, state.step + stored)
                    goals[i] = layout.encode(tasks[i].goal)  # type: ignore[arg-type]
                elif task.goal != pursued:
                    goals[i] = layout.encode(task.goal)  # type: ignore[arg-type]
            obs, labels = next_obs, next_labels
            state.step += stored
            tother = time.perf_counter()
            state.times["other_s"] += tother - tenv

            # --- gradient updates ---
            if state.step >= cfg.agent.learning_starts and len(buffer) > 0:
                state.updates_owed += stored * cfg.agent.updates_per_step
                while state.updates_owed >= 1.0:
                    batch = buffer.sample(cfg.agent.batch_size, rng).to_torch(agent.device)
                    for k, v in agent.update(batch).items():
                        state.loss_sums[k] = state.loss_sums.get(k, 0.0) + v
                    state.loss_count += 1
                    state.updates_owed -= 1.0
            state.times["learner_s"] += time.perf_counter() - tother

            # --- explorer refresh: LSPI, plausibility, recombination, edge values ---
            if state.step - state.last_refresh_step >= xcfg.refresh_every:
                if explorer.lspi_due(state.step):
                    explorer.fit_gvfs(state.step, buffer, rng)
                explorer.refresh(state.step)
                state.last_refresh_step = state.step
            if state.step // xcfg.log_every > state.last_log_step // xcfg.log_every:
                write_rows()
            if state.step // cfg.eval_every > state.last_eval_step // cfg.eval_every:
                evaluate()
            if progress is not None:
                status = {
                    "total": cfg.total_steps,
                    "sps": (state.step - state.steps_at_last_row) / max(time.perf_counter() - wall_start - state.wall_at_last_row, 1e-9),
                    "hypothesis": tasks[0].hypothesis.formula,
                    "recent_success": float(np.mean(recent)) if recent else math.nan,
                    "plausible_goals": len(explorer.plausible_goals()),
                    "tracked_goals": len(explorer.tracker),
                    "hypotheses_sampled": explorer.sampled,
                    "last_row": last_row,
                }
                progress(state.step, status)

        # --- chunk end: open segments stored as truncated, running tasks logged, checkpoint ---
        for i in range(num_envs):
            if len(segments[i]) and tasks[i].goal is not None:
                segments[i].store(buffer, layout.encode(tasks[i].goal), env_terminated=False)  # type: ignore[arg-type]
            if not resetting[i]:
                explorer.end_task(tasks[i], i, "interrupted", state.step)
        state.chunk += 1
        state.recent = list(recent)
        if state.step >= cfg.total_steps:
            explorer.flush_queue(state.step)
            if state.last_log_step != state.step:
                write_rows()
            if state.last_eval_step != state.step:
                evaluate()
        checkpoint()
        chunks_run += 1
        if stop_after_chunks is not None and chunks_run >= stop_after_chunks and state.step < cfg.total_steps:
            return ExploreResult(state.step, run_dir, last_row, finished=False)

    return ExploreResult(state.step, run_dir, last_row, finished=True)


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
    n = env.num_envs
    for start in range(0, len(compiled), n):
        batch = compiled[start : start + n]
        obs, info = env.reset(seed=[seeds[(start + k) % len(seeds)] for k in range(n)])
        labels = read_labels(info["label"], propositions, n)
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
            labels = read_labels(info["label"], propositions, n)
            ending = terminated | truncated
        outcomes += result
    return outcomes
