#!/usr/bin/env bash
# Installs ltlx (editable, with the test extras) into a virtual environment, by default ./.venv.
#
# torch: on a machine without an NVIDIA GPU the CPU build is installed first, so that resolving
# ltlx's `torch>=2.2` requirement never pulls the multi-GB CUDA build from PyPI. GPU machines get
# PyPI's default (CUDA) build of the newest release. An already installed torch is left alone.
#
# Usage: bash scripts/install.sh            # creates/uses ./.venv
#        LTLX_VENV=/path bash scripts/install.sh
#        LTLX_VENV=none bash scripts/install.sh   # install into the current interpreter
#        LTLX_EXTRAS=dev,ray bash scripts/install.sh   # other extras (default: dev)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

venv="${LTLX_VENV:-.venv}"
if [ "$venv" != "none" ]; then
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  py="$venv/bin/python"
else
  py="$(command -v python3)"
fi

# pip's warnings (running as root, script locations, deprecations of build back ends) would open
# every test log; its messages are kept and shown only when an install fails.
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore PIP_NO_WARN_SCRIPT_LOCATION=1
pip_install() {
  local log
  log="$(mktemp)"
  if ! "$py" -m pip install -q "$@" >"$log" 2>&1; then
    cat "$log" >&2
    rm -f "$log"
    return 1
  fi
  rm -f "$log"
}

if ! "$py" -c "import torch" >/dev/null 2>&1; then
  if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then
    pip_install torch
  elif "$py" - <<'PY' >/dev/null 2>&1
import urllib.request
urllib.request.urlopen("https://download.pytorch.org/whl/cpu/torch/", timeout=5)
PY
  then
    pip_install torch --index-url https://download.pytorch.org/whl/cpu
  else
    # No route to PyTorch's CPU index (an offline mirror): take the release that such mirrors
    # ship as a CPU build.
    pip_install "torch==2.13.0"
  fi
fi
pip_install -e ".[${LTLX_EXTRAS:-dev}]"
echo "$py"
