#!/usr/bin/env bash
# The main job: the simulator on the default scenario (the paper's pylon course).
# With a display it opens the interactive drive; without one it runs the course
# headless and renders frames, and says so.
set -euo pipefail
cd "$(dirname "$0")/.."
deps_env=$(scripts/deps.sh --window)  # fails here when packages are missing
eval "$deps_env"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"; chmod 700 "$XDG_RUNTIME_DIR"
cargo build --release --locked --bin rollsim
scenario="${1:-scenarios/pylon_course.toml}"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec target/release/rollsim drive "$scenario"
fi
echo "rollsim: no display: running $scenario headless (use 'rollsim drive' on a desktop)"
target/release/rollsim run "$scenario" --out out/main
target/release/rollsim render "$scenario" --at 12,19.3,22 --camera chase --out out/main/frames
echo "rollsim: telemetry, summary and frames are in out/main/ (rollsim plot out/main draws the paper's Fig. 5 and 6)"
