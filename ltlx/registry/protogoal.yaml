# Proto-goal RL (Bagaria & Schaul 2023) in ltlx's engine (README "Baselines: Proto-goal RL").
# `method: protogoal` = the ltlx explorer's goal manager (tracking, novelty, R(g), LSPI plausibility,
# recombination) and low-level learner, with a bandit high level: one plausible goal per pursuit,
# drawn ∝ R(g) + novel(g); no LTL during training. Evaluated on the same suites as the explorer by
# following the task graph greedily, one edge at a time (ltlx/baselines/protogoal/policy.py).
# Each entry copies its ltlx counterpart's settings (env, budget, learner, explorer keys), so the
# curves are comparable; task_graph.templates is unused by the bandit (kept equal for the explorer).
experiments:
  zones-protogoal:
    description: "Proto-goal RL (bandit over plausible goals, same goal manager and SAC+HER) on ZoneEnv; avoidance suite, greedy edge pursuit."
    method: protogoal
    env: {name: zones, num_envs: 16}
    task_graph:
      goal_space: full
      templates: [sequence-1, sequence-2, sequence-3, chained-until-2, chained-until-3]
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
    checkpoint_every: 50000
    agent:
      # the ZoneEnv low-level recipe, as in `zones`
      sac: {gamma: 0.99, init_alpha: 0.0003, autotune_alpha: false, backup_entropy: false}
      replay: {capacity: 1000000, n_step: 10}
      action_noise_beta: 1.0
      batch_size: 256
      learning_starts: 5000
      updates_per_step: 0.25
    explorer:
      edge_step_budget: 300
      refresh_every: 5000
      log_every: 10000
      lspi: {every: 20000, warmup: 10000, samples: 5000}
    presets:
      quick:
        total_steps: 40000
        checkpoint_every: 20000
        eval_every: 20000
        env.num_envs: 8
        agent.learning_starts: 2000
        explorer.refresh_every: 2000
        explorer.log_every: 5000
        explorer.lspi.every: 10000
        explorer.lspi.warmup: 4000
  minigrid-protogoal:
    description: "Proto-goal RL (bandit over plausible goals, same goal manager and DQN+HER) on MiniGrid two keys / two doors; unlock suite, greedy edge pursuit."
    method: protogoal
    env: {name: minigrid, num_envs: 8, kwargs: {observation: rgb}}
    task_graph:
      goal_space: full
      templates: [sequence-1, sequence-2, sequence-3, sequence-4]
    seed: 0
    total_steps: 1000000
    eval_suite: minigrid-unlock
    eval_every: 50000
    checkpoint_every: 50000
    agent:
      dqn: {gamma: 0.99, encoder: cnn, cnn_patch: 8, eps_decay_steps: 100000}  # as `minigrid`'s learner
      replay: {capacity: 200000}
      batch_size: 128
      learning_starts: 5000
      updates_per_step: 0.25
    explorer:
      edge_step_budget: 100
      refresh_every: 5000
      log_every: 10000
      lspi: {every: 20000, warmup: 10000, samples: 5000}
    presets:
      # as `minigrid`'s: the symbolic view and an MLP (the 2-core CPU benchmark)
      symbolic:
        env.kwargs: {observation: symbolic}
        agent.dqn.encoder: flat
      # The symbolic preset on the paper's single fixed layout (training and evaluation), the
      # setting the paper reports as "too easy"; the default draws a layout per episode.
      reference:
        env.kwargs: {observation: symbolic, layout: reference}
        agent.dqn.encoder: flat
        eval_suite: minigrid-reference
      quick:
        total_steps: 20000
        checkpoint_every: 10000
        eval_every: 10000
        env.num_envs: 4
        env.kwargs: {observation: symbolic}
        agent.dqn.encoder: flat
        agent.dqn.eps_decay_steps: 10000
        agent.replay.capacity: 50000
        agent.learning_starts: 1000
        explorer.refresh_every: 2000
        explorer.log_every: 5000
        explorer.lspi.every: 5000
        explorer.lspi.warmup: 2000
  # The toy grid: the tests train this entry (tests/baselines/test_protogoal.py).
  toy-protogoal:
    description: "Proto-goal RL on the 5x5 toy grid (Double DQN + HER, settings of `toy`); toy suite, greedy edge pursuit."
    method: protogoal
    env: {name: toy, num_envs: 8}
    task_graph:
      goal_space: full
      templates: [sequence-1, sequence-2, chained-until-2, chained-until-3]
    seed: 0
    total_steps: 30000
    eval_suite: toy
    eval_every: 10000
    checkpoint_every: 10000
    agent:
      dqn: {gamma: 0.9, lr: 0.001, hidden: [64, 64], eps_decay_steps: 8000, target_update_interval: 100}
      replay: {capacity: 100000}
      batch_size: 128
      learning_starts: 500
      updates_per_step: 1.0
    explorer:
      edge_step_budget: 25
      refresh_every: 1000
      log_every: 2000
      lspi: {every: 5000, warmup: 1000, samples: 3000}
    presets:
      quick: {total_steps: 6000, checkpoint_every: 3000, eval_every: 3000}
