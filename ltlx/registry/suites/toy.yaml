# Toy-grid evaluation suite (ltlx/Toy-v0, props a, b, c; 5 × 5 grid, 50-step time limit). Written
# by hand for fast tests of `ltlx eval`: sequencing with avoidance. At most one proposition is
# avoided at a time, so every task is solvable on every layout (one cell cannot cut a 5 × 5 grid).
suites:
  toy:
    description: "Toy grid: reach, sequence and avoid over a, b, c; 8 tasks on fixed layouts."
    env: toy
    gamma: 0.99
    generator: ""
    tasks: &toy_tasks
      - {name: toy-reach-a, formula: "F a", layout_seed: 0}
      - {name: toy-avoid-b-until-a, formula: "!b U a", layout_seed: 1}
      - {name: toy-seq-ab, formula: "F(a & F b)", layout_seed: 2}
      - {name: toy-avoid-c-seq-ba, formula: "!c U (b & F a)", layout_seed: 3}
      - {name: toy-chain-abc, formula: "F(a & F(b & F c))", layout_seed: 4}
      - {name: toy-until-2, formula: "!b U (a & (!c U b))", layout_seed: 5}
      - {name: toy-avoid-a-until-c, formula: "!a U c", layout_seed: 6}
      - {name: toy-seq-cb-avoid-a, formula: "!a U (c & (!a U b))", layout_seed: 7}
  toy-continuous:
    description: "The toy suite's tasks on the continuous-action toy grid (ltlx/ToyContinuous-v0)."
    env: toy-continuous
    gamma: 0.99
    generator: ""
    tasks: *toy_tasks
