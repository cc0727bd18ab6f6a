# ZoneEnv baselines run in ltlx's engine (README "Baselines: LTL2Action and GCRL-LTL").
# Same env, seed, budget, evaluation suite and CSV schema as `zones`, so `ltlx plot` overlays them.
# The learner of gcrl-ltl is the shared `agent:` section; LTL2Action's PPO is its own `ltl2action:` section.
experiments:
  zones-ltl2action:
    description: "LTL2Action (R-GCN over the progressed formula, PPO), trained on Until_1_2_1_1; avoidance suite."
    method: ltl2action
    env: {name: zones, num_envs: 16}
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
  zones-gcrl: &zones_gcrl
    description: "GCRL-LTL (reach(p) policy without LTL, value-cost planning, run-time avoidance); avoidance suite."
    method: gcrl-ltl
    env: {name: zones, num_envs: 16}
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
    agent: &zones_gcrl_agent
      # ltlx's ZoneEnv SAC recipe (as `zones`: noise, n-step, alpha, batch, updates per step), so both
      # methods get the same low-level learner and update budget; no HER (GCRL-LTL's training has none).
      sac: {gamma: 0.998, init_alpha: 0.0003, autotune_alpha: false, backup_entropy: false}
      replay: {capacity: 1000000, relabel_ratio: 0.0, n_step: 10}
      action_noise_beta: 1.0
      batch_size: 256
      learning_starts: 5000
      updates_per_step: 0.25
    gcrl:
      # the reach-primitive check in metrics.csv (up to 1000 steps an episode); the LTL-suite curve
      # in RUN/eval/ is the comparison
      eval_episodes: 20
  # GCRL-LTL on DeepLTL's variant, beside `zones-deepltl`: the baseline on the same suites
  # (`deepltl-finite`, and `deepltl-infinite` with its Büchi loops via ltlx eval --tasks).
  zones-deepltl-gcrl:
    <<: *zones_gcrl
    description: "GCRL-LTL on DeepLTL's ZoneEnv variant (reach(p) policy, value-cost planning, Büchi loops); deepltl-finite suite."
    env: {name: zones-deepltl, num_envs: 16}
    eval_suite: deepltl-finite
    agent:
      <<: *zones_gcrl_agent
      # leaving the arena scored as a failure, as in `zones-deepltl`
      replay: {capacity: 1000000, relabel_ratio: 0.0, n_step: 10, termination_reward: -1.0}
  # Small versions on the toy grids, for tests and quick looks (`ltlx train toy-ltl2action`).
  toy-ltl2action:
    description: "LTL2Action on the toy grid (PPO + R-GCN), trained on Until_1_1_1_1 tasks; evaluated on the toy suite."
    method: ltl2action
    env: {name: toy, num_envs: 8}
    seed: 0
    total_steps: 60000
    eval_suite: toy
    eval_every: 20000
    checkpoint_every: 5120
    ltl2action:
      sampler: Until_1_1_1_1
      num_threads: 1
      ppo: {frames_per_proc: 64, epochs: 4, batch_size: 256, gamma: 0.94, lr: 0.003, entropy_coef: 0.01}
  toy-gcrl:
    description: "GCRL-LTL on the continuous toy grid: reach(p) SAC primitives; LTL tasks via ltlx eval --run RUN --tasks toy-continuous."
    method: gcrl-ltl
    env: {name: toy-continuous, num_envs: 4}
    seed: 0
    total_steps: 8000
    eval_suite: toy-continuous
    eval_every: 4000
    checkpoint_every: 100000
    agent:
      sac: {gamma: 0.9, actor_lr: 0.001, critic_lr: 0.001, hidden: [64, 64]}
      replay: {relabel_ratio: 0.8}
      batch_size: 128
      learning_starts: 500
      updates_per_step: 0.5
      num_threads: 1
    gcrl:
      eval_episodes: 50
      edge_step_budget: 50
