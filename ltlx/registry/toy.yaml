# The toy grid (ltlx/Toy-v0: 5 × 5, propositions a, b, c): the explorer end to end in minutes.
# `ltlx train toy` (about 2 minutes on 2 cores); the tests train the same entry with --set overrides.
experiments:
  toy:
    description: "ltlx explorer on the 5x5 toy grid (Double DQN + HER); evaluated on the toy suite."
    method: ltlx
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
