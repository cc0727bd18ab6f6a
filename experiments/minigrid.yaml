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
