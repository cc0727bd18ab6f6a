#!/usr/bin/env bash
# Installs ltlx into ./.venv (scripts/install.sh) and runs the main job end to end on a small default
# (under 10 minutes on a 2-core CPU):
#   1. compile the paper's example formula (§4.1) and draw its task graph (Figure 2 style);
#   2. train the LTL explorer on ZoneEnv with the `quick` preset (its learning curve is evaluated
#      on the avoidance suite as it trains);
#   3. evaluate the trained run on the avoidance suite (one episode per task, 50 tasks);
#   4. plot the learning curve (Figure 3 style: success rate and discounted return).
# The last line printed is the path of the figure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
py="$(bash scripts/install.sh | tail -n 1)"
bin="$(dirname "$py")"
results="${LTLX_RESULTS:-results}"
mkdir -p "$results/quickstart"
"$bin/ltlx" compile '!y U (w & (!j U r))' --env zones --out "$results/quickstart/taskgraph.png"
run="$("$bin/ltlx" train zones --preset quick --results "$results" | tail -n 1)"
"$bin/ltlx" eval --tasks avoidance --run "$run" --episodes 1
"$bin/ltlx" plot "$run" --out "$run/learning_curve.png" | tail -n 1
