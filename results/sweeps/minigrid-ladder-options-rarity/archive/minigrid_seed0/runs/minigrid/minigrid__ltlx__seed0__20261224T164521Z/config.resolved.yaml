name: minigrid
description: ltlx explorer on MiniGrid two keys / two doors (RGB observations), no
  reward shaping.
method: ltlx
env:
  name: minigrid
  num_envs: 8
  kwargs:
    observation: symbolic
task_graph:
  goal_space: full
  templates:
  - sequence-1
  - sequence-2
  - sequence-3
  - sequence-4
seed: 0
total_steps: 300000
eval_suite: minigrid-unlock
extra_eval_suites: []
eval_every: 50000
eval_episodes: 20
device: cpu
agent:
  algo: auto
  sac:
    gamma: 0.98
    tau: 0.005
    actor_lr: 0.0003
    critic_lr: 0.0003
    alpha_lr: 0.0003
    init_alpha: 0.1
    autotune_alpha: true
    target_entropy_per_dim: -1.0
    backup_entropy: true
    hidden:
    - 256
    - 256
    distance_inputs: raw
    action_range: full
    goal_inputs: flat
    role_width: 32
  dqn:
    gamma: 0.99
    lr: 0.0005
    tau: 1.0
    target_update_interval: 250
    eps_start: 1.0
    eps_end: 0.05
    eps_decay_steps: 25000
    eps_per_goal: true
    eps_goal_clock: goal
    self_loop_guard: false
    random_action_floor: null
    max_grad_norm: 10.0
    value_bounds:
    - -1.0
    - 1.0
    hidden:
    - 256
    - 256
    encoder: flat
    cnn_patch: 8
    goal_inputs: flat
    role_width: 32
  replay:
    capacity: 200000
    strategy: future
    relabel_ratio: 0.8
    maintain_prob: 0.5
    n_step: 1
    hindsight_violations: true
    relabel_changed: true
    relabel_rarity: 1.0
    reach_literals: 1
    violation_share: 0.0
    stay_share: 0.0
    termination_reward: 0.0
  batch_size: 128
  learning_starts: 5000
  updates_per_step: 0.25
  action_noise_beta: null
  action_noise_length: 1000
  num_threads: 1
explorer:
  tau_reachable: 0.1
  tau_controllable: 0.05
  controllable_rule: gap-above
  mastered_controllable: false
  eval_mastered_controllable: null
  tau_proven: null
  passive_fraction: 0.5
  count_mode: onset
  success_window: 20
  min_attempts: 5
  tau_mastered: 0.7
  recombination:
    enabled: true
    max_literals: 3
    max_tracked: 64
  lspi:
    every: 20000
    warmup: 10000
    iterations: 2
    samples: 5000
    gamma: 0.95
    ridge: 0.01
    features: critic-goal
    feature_dim: 16
    action_bins: 3
    min_positives: 0
  weight_rule: value
  value_floor: 0.001
  edge_values: critic
  states_per_node: 32
  memory_per_label: 16
  evidence_strength: 10.0
  evidence_pooling: false
  relaxation_bound: true
  event_observed: false
  edge_observed: condition
  evidence_memory: 100
  current_state_first_edge: true
  strengthen_goals: true
  novel_max: 0.1
  l_max: 3
  max_resamples: 30
  queue_pick: 5
  queue_refill: 10
  pick_rule: first-edge
  precondition_rate: 0.3
  precondition_window: 5
  return_unpicked: false
  use_compile_cache: true
  edge_step_budget: 100
  exclude_deviations: false
  eval_retries: 1
  eval_epsilon: 0.05
  stay_goal: maintain
  forced_edges: true
  refresh_every: 5000
  log_every: 10000
ltl2action: null
gcrl: null
checkpoint_every: 50000
presets:
  symbolic:
    env.kwargs:
      observation: symbolic
    agent.dqn.encoder: flat
  reference:
    env.kwargs:
      observation: symbolic
      layout: reference
    agent.dqn.encoder: flat
    eval_suite: minigrid-reference
  reference-tuned:
    env.kwargs:
      observation: symbolic
      layout: reference
    agent.dqn.encoder: flat
    eval_suite: minigrid-reference
    eval_every: 25000
    agent.updates_per_step: 1.0
    agent.replay.relabel_changed: true
    agent.dqn.eps_per_goal: true
    agent.dqn.eps_decay_steps: 25000
    explorer.eval_epsilon: 0.05
    explorer.evidence_strength: 10
    explorer.precondition_rate: 0.3
    explorer.relaxation_bound: true
  quick:
    total_steps: 20000
    checkpoint_every: 10000
    eval_every: 10000
    env.num_envs: 4
    env.kwargs:
      observation: symbolic
    agent.dqn.encoder: flat
    agent.dqn.eps_decay_steps: 10000
    agent.replay.capacity: 50000
    agent.learning_starts: 1000
    explorer.refresh_every: 2000
    explorer.log_every: 5000
    explorer.lspi.every: 5000
    explorer.lspi.warmup: 2000
