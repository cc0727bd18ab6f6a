# ZoneEnv baselines run in ltlx's engine (issue 8; README "Baselines: LTL2Action and GCRL-LTL").
# Same env, seed, budget, evaluation suite and CSV schema as `zones`, so `ltlx plot` overlays them.
# Hyperparameters are the defaults of LTL2ActionConfig / GCRLConfig (ltlx/baselines/*/policy.py).
experiments:
  zones-ltl2action:
    description: "LTL2Action (R-GCN over the progressed formula, PPO), trained on Until_1_2_1_1; avoidance suite."
    method: ltl2action
    env: {name: zones, num_envs: 16}
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
  zones-gcrl:
    description: "GCRL-LTL (reach(p) policy without LTL, value-cost planning, run-time avoidance); avoidance suite."
    method: gcrl-ltl
    env: {name: zones, num_envs: 16}
    seed: 0
    total_steps: 1000000
    eval_suite: avoidance
    eval_every: 50000
