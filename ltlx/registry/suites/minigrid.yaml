# MiniGrid two keys / two doors evaluation suite (paper §4.2, Figure 4). Written by hand.
# One task formula on 20 fixed layouts; layout_seed is the episode's reset seed (equivalently the
# env kwarg layout_seed). Optimal solution lengths of these layouts (ltlx.envs.minigrid.solver),
# seeds 0..19: 28 17 21 22 15 27 24 20 22 19 17 22 24 22 26 26 21 19 29 23.
suites:
  minigrid-unlock:
    description: "Pick up the red and green keys and unlock both doors (one-item inventory, so one key must be dropped); 20 fixed layouts, max_steps 250."
    env: minigrid
    gamma: 0.99
    generator: ""
    tasks:
      - {name: "unlock-000", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 0}
      - {name: "unlock-001", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 1}
      - {name: "unlock-002", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 2}
      - {name: "unlock-003", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 3}
      - {name: "unlock-004", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 4}
      - {name: "unlock-005", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 5}
      - {name: "unlock-006", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 6}
      - {name: "unlock-007", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 7}
      - {name: "unlock-008", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 8}
      - {name: "unlock-009", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 9}
      - {name: "unlock-010", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 10}
      - {name: "unlock-011", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 11}
      - {name: "unlock-012", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 12}
      - {name: "unlock-013", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 13}
      - {name: "unlock-014", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 14}
      - {name: "unlock-015", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 15}
      - {name: "unlock-016", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 16}
      - {name: "unlock-017", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 17}
      - {name: "unlock-018", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 18}
      - {name: "unlock-019", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 19}
  # The paper's setting as far as its Figure 4 shows it: one fixed layout (both keys in the left
  # room, both doors at mid-height; `ltlx.envs.minigrid.REFERENCE_LAYOUT`, optimal solution 24
  # steps). The layout comes from the env (kwarg `layout: reference`, the `reference` preset of
  # `minigrid` and `minigrid-protogoal`); layout_seed is then only the reset seed.
  minigrid-reference:
    description: "The unlock task on the env's fixed layout (kwarg layout: reference, the paper's single layout); max_steps 250."
    env: minigrid
    gamma: 0.99
    generator: ""
    tasks:
      - {name: "unlock-reference", formula: "F holding_red_key & F holding_green_key & F red_door_unlocked & F green_door_unlocked", layout_seed: 0}
