#!/usr/bin/env bash
# Installs ltlx into ./.venv (scripts/install.sh) and runs the main job end to end on a small default:
# compile the paper's example formula (§4.1) for ZoneEnv, show its automaton and task graph, and draw
# the task graph (Figure 2 style). Prints the path of the figure last.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
py="$(bash scripts/install.sh | tail -n 1)"
bin="$(dirname "$py")"
out="${LTLX_QUICKSTART_OUT:-results/quickstart}"
mkdir -p "$out"
"$bin/ltlx" compile '!y U (w & (!j U r))' --env zones --goal-space reach+maintain_neg --out "$out/taskgraph.png"
echo "$out/taskgraph.png"
