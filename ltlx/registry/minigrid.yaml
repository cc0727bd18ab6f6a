# MiniGrid two-keys/two-doors experiments (paper §4.2, Figure 4).
experiments:
  minigrid:
    description: "ltlx explorer on MiniGrid two keys / two doors (RGB observations), no reward shaping."
    method: ltlx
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
      # cnn_patch 8: one 8 x 8 convolution per grid tile (obs_tile_size 8), 8x cheaper per update
      # than a full-resolution first layer (BENCHMARKS.md, "MiniGrid CNN update")
      dqn: {gamma: 0.99, encoder: cnn, cnn_patch: 8, eps_decay_steps: 100000}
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
      # MiniGrid's symbolic 7x7x3 view and an MLP instead of RGB and the CNN: on a 2-core CPU a CNN
      # update (batch 128, 56x56) takes ~0.08 s, so 300k steps would need ~2 h of updates.
      symbolic:
        env.kwargs: {observation: symbolic}
        agent.dqn.encoder: flat
      # The symbolic preset on the paper's single fixed layout (training and evaluation), the
      # setting the paper reports as "too easy"; the default draws a layout per episode.
      reference:
        env.kwargs: {observation: symbolic, layout: reference}
        agent.dqn.encoder: flat
        eval_suite: minigrid-reference
      # The reference layout with the learner and explorer settings that got furthest there
      # (BENCHMARKS.md "MiniGrid diagnostic ladder"): 4x the updates, hindsight goals from changed
      # literals, one ε schedule per goal, edge values that hear the pursuit record and the
      # relaxation bound, precondition hypotheses, a little ε in evaluation. ~25 min per 150k
      # steps on a free core of a 2-core CPU.
      reference-tuned:
        env.kwargs: {observation: symbolic, layout: reference}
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
      # Symbolic observations and a short budget: a few minutes on a 2-core CPU.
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
