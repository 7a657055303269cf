#!/usr/bin/env bash
# Quickstart, command 2: set up .venv (once), lint, and run the whole test suite.
set -euo pipefail
. "$(dirname "$0")/_setup.sh"
PY_DIRS="ship_landing_env predictors agents assets scripts tests"
ruff check $PY_DIRS
ruff format --check $PY_DIRS
mypy
set +e
python -m pytest -n 2 "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "error: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
