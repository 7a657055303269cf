#!/usr/bin/env bash
# Quickstart, command 1: set up .venv (once) and run the main job on its defaults.
set -euo pipefail
. "$(dirname "$0")/_setup.sh"
ship-landing demo "$@"
