#!/usr/bin/env bash
# Runs every test of rollsim: installs/checks the Debian packages, starts a
# virtual X server for the windowed smoke test, then runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
deps_env=$(scripts/deps.sh --window)  # fails here when packages are missing
eval "$deps_env"
# The goldens are made on lavapipe: the tests render there whatever GPU the machine has.
if [[ -n "${ROLLSIM_TEST_VK_ICD:-}" ]]; then export VK_DRIVER_FILES="$ROLLSIM_TEST_VK_ICD"; fi
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"; chmod 700 "$XDG_RUNTIME_DIR"
xvfb_pid=""
if [[ -z "${DISPLAY:-}" ]]; then
  export DISPLAY=:97
  Xvfb "$DISPLAY" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
  xvfb_pid=$!
  trap '[[ -n "$xvfb_pid" ]] && kill "$xvfb_pid" 2>/dev/null || true' EXIT
  sleep 1
fi
cargo test --workspace --all-targets --locked "$@"
scripts/test-slurm.sh  # the cluster path: a one-node Slurm runs docs/cluster/slurm-array.sh (installs slurm-wlm, munge)
scripts/test-python.sh  # the Python package (crates/rollsim-py): venv, maturin, pytest
