#!/usr/bin/env bash
# Installs ltlx into ./.venv (see scripts/install.sh) and runs the default test suite (slow tests excluded).
#   bash scripts/test.sh            # default suite
#   bash scripts/test.sh --slow     # only the tests marked slow (installs the ray extra for them)
#   bash scripts/test.sh -k compile # extra arguments go to pytest (-n 0: one process, no workers)
# Tests run in one worker process per core (pytest-xdist); each test is self-contained. Idle workers
# take queued tests from busy ones (--dist worksteal), so a few long tests do not leave a core idle.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
extras=dev
[ "${1:-}" = "--slow" ] && extras=dev,ray  # the Ray backend's slow test runs on a real local Ray instance
py="$(LTLX_EXTRAS=$extras bash scripts/install.sh | tail -n 1)"
export PYTHONHASHSEED=0 MPLBACKEND=Agg
if [ "${1:-}" = "--slow" ]; then
  shift
  exec "$py" -m pytest -n auto --dist worksteal -m slow "$@"
fi
exec "$py" -m pytest -n auto --dist worksteal "$@"
