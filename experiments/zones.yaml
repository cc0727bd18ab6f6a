# ZoneEnv experiments (paper §4.1). Run with `ltlx train EXPERIMENT`; inspect with `ltlx experiments EXPERIMENT`.
experiments:
  zones:
    description: "ltlx explorer on ZoneEnv; evaluated on the avoidance suite (Figure 3)."
    method: ltlx
    env: {name: zones, num_envs: 16}
    task_graph:
      # full: Table 1 turns the avoidance tasks' first edge into reach(W & !J & !R) ∧ maintain(!Y);
      # reach+maintain_neg would drop it (reach(!p)), leaving only implausible edges to plan on.
      goal_space: full
      templates: [sequence-1, sequence-2, sequence-3, chained-until-2, chained-until-3]
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
