#!/usr/bin/env bash
# The main job: the simulator on the default scenario (the paper's pylon course).
# With a display it opens the interactive drive; without one it replays the
# shipped pylon-course drive with and without the RAC (the compare view,
# headless): frames with both trucks, figures, compare.json and the video
# (compare.mp4, 1280x720 at 30 fps) in out/main/, and one paragraph with both
# outcomes.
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
echo "rollsim: no display: the paper's pylon course (examples/demo_drive) with and without rac-backup, headless (use 'rollsim drive' on a desktop)"
target/release/rollsim replay examples/demo_drive --compare --out out/main --video out/main/compare.mp4
echo "rollsim: the video (compare.mp4), frames of both trucks (compare_both_*.png), figures, compare.json and each run's telemetry (rac-on/, rac-off/) are in out/main/"
