# ZoneEnv experiments (paper §4.1). Run with `ltlx train EXPERIMENT`; inspect with `ltlx experiments EXPERIMENT`.
experiments:
  zones: &zones
    description: "ltlx explorer on ZoneEnv; evaluated on the avoidance suite (Figure 3), and on longer (chain) and unseen (generalization) formula shapes."
    method: ltlx
    env: {name: zones, num_envs: 16}
    task_graph: &zones_graph
      # full: Table 1 turns the avoidance tasks' first edge into reach(W & !J & !R) ∧ maintain(!Y);
      # reach+maintain_neg would drop it (reach(!p)), leaving only implausible edges to plan on.
      goal_space: full
      templates: [sequence-1, sequence-2, sequence-3, chained-until-2, chained-until-3]
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    extra_eval_suites: [chain, generalization]
    eval_every: 50000
    checkpoint_every: 50000
    agent: &zones_agent
      # The ZoneEnv low-level recipe (README "Low-level learner"; benchmarks/lowlevel_zones.py):
      # pink exploration noise, 10-step returns, no entropy term in the critic's target, and the
      # lidar read at half its gain, exp(-d/2), so that far zones still register: chain 0.95
      # against 0.84 at 750k over three paired seeds (BENCHMARKS.md "The lidar at half its gain").
      # Each colour's lidar read by the role the goal gives it, one network for all colours:
      # avoidance 0.99 against 0.86 at 300k over three paired seeds, chain and generalization
      # 0.98 at 300k against 0.95 and 0.94 at 750k (BENCHMARKS.md "The lidar read by role").
      sac: &zones_sac {gamma: 0.99, init_alpha: 0.0003, autotune_alpha: false, backup_entropy: false, distance_inputs: sqrt, goal_inputs: propositions}
      replay: {capacity: 1000000, n_step: 10}
      action_noise_beta: 1.0
      batch_size: 256
      learning_starts: 5000
      updates_per_step: 0.25
    explorer: &zones_explorer
      edge_step_budget: 300
      refresh_every: 5000
      log_every: 10000
      lspi: {every: 20000, warmup: 10000, samples: 5000}
      # Training judges plausibility by the paper's rule (the GVF gap). The trained policy's plans
      # also count a goal as controllable when its recent pursuits succeed more than half the time:
      # the gap of an often-reached zone dips under tau2 and every long task would lose its plans
      # (BENCHMARKS.md "ZoneEnv: long tasks"; `zones-mastered` uses the proof in training too).
      eval_mastered_controllable: true
      tau_proven: 0.5
      # Infinite tasks: a stay (the loop of FG y) is pursued by its reach form, reach(y) ∧
      # maintain(!j), the shape training practises; its own goal, the safety goal maintain(y & !j),
      # is one co-safe training never poses unless agent.replay.stay_share practises it
      # (BENCHMARKS.md "Infinite-horizon tasks: stays").
      stay_goal: reach
    presets:
      # The README's first command: finishes in under 10 minutes on a 2-core CPU.
      quick:
        extra_eval_suites: []
        total_steps: 40000
        checkpoint_every: 20000
        eval_every: 20000
        env.num_envs: 8
        agent.learning_starts: 2000
        explorer.refresh_every: 2000
        explorer.log_every: 5000
        explorer.lspi.every: 10000
        explorer.lspi.warmup: 4000
  # The proof rule in training as well: stronger on long tasks late (chain 0.92 against 0.86 at
  # 750k), weaker early (avoidance 0.58 against 0.84 at 300k, seed 0); BENCHMARKS.md "ZoneEnv: long tasks".
  zones-mastered:
    <<: *zones
    description: "ltlx explorer on ZoneEnv with the proof rule (mastered_controllable) in training too: for long tasks at 750k+ steps."
    explorer:
      <<: *zones_explorer
      mastered_controllable: true
  # DeepLTL's variant of ZoneEnv (blue, green, magenta, yellow zones), evaluated with DeepLTL's
  # finite-horizon test formulas; DeepLTL's published figures are in published/deepltl_zones.csv.
  zones-deepltl:
    <<: *zones
    description: "ltlx explorer on DeepLTL's ZoneEnv variant; evaluated on DeepLTL's finite-horizon formulas (deepltl-finite)."
    env: {name: zones-deepltl, num_envs: 16}
    # Evaluations plan on task graphs read one zone at a time (zones never overlap); training keeps
    # Table 1's goals. Planned so, the default's three 300k seeds patrol three zones at 0.85 of the
    # oracle's visits against 0.77, deepltl-finite level; trained so as well, two seeds lost
    # patrols and finite tasks (BENCHMARKS.md "Goals read one zone at a time").
    task_graph: {<<: *zones_graph, exclusive: true, exclusive_in_training: false}
    eval_suite: deepltl-finite
    extra_eval_suites: []
    agent:
      <<: *zones_agent
      # DeepLTL's lidar already reads exp(-d/2), the reading `sqrt` gives on the faithful env.
      # Half of each minibatch also learns the goal after the current one (the pair target; the
      # explorer still hands the policy one goal, explorer.next_goal false): the three-zone patrol
      # +0.53 accepting visits over three paired seeds at 300k (p = 0.004), deepltl-finite level.
      # On the faithful env the patrols fell with it on two seeds, so `zones` keeps it off
      # (BENCHMARKS.md "Legs that arrive ready for the next").
      sac: {<<: *zones_sac, distance_inputs: raw, next_goal_share: 0.5}
      # Leaving the arena ends a DeepLTL episode; scored as a failure the agent learns to stay
      # inside (BENCHMARKS.md "ZoneEnv: long tasks": out-of-bounds endings 25 % -> 7 % at 200k).
      replay: {capacity: 1000000, n_step: 10, termination_reward: -1.0}
    explorer:
      <<: *zones_explorer
      # as its 750k run was trained (BENCHMARKS.md "ZoneEnv: long tasks")
      mastered_controllable: true
