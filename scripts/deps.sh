#!/usr/bin/env bash
# Checks (and, as root with apt, installs) the Debian packages rollsim needs.
# Usage: eval "$(scripts/deps.sh [--window])"   (--window adds Xvfb and the X client libraries)
# Messages go to stderr; stdout carries only `export` lines for the caller to eval.
set -euo pipefail
# g++ and nasm build the bundled OpenH264 of `--video` (nasm: its SIMD kernels).
pkgs=(pkg-config g++ nasm libudev-dev mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri libgles2)
if [[ "${1:-}" == "--window" ]]; then
  pkgs+=(xvfb libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxtst6 x11-apps)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "rollsim: installing missing Debian packages: ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >&2
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  else
    echo "rollsim: missing Debian packages: ${missing[*]}" >&2
    echo "install them with: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
command -v cargo >/dev/null || { echo "rollsim: cargo not found: install Rust (rustup) 1.85 or newer" >&2; exit 1; }
# Mesa's lavapipe (CPU Vulkan): the tests render their goldens on it
# (scripts/test.sh sets VK_DRIVER_FILES=$ROLLSIM_TEST_VK_ICD). Every other
# command uses the machine's GPU (wgpu asks for the high-performance adapter,
# and `drive` / `render` print the one they got); lavapipe is pinned for them
# only where the machine has no GPU device node (/dev/dri/renderD*, /dev/nvidia*:
# Mesa's ICD files for GPUs are installed even without the hardware), or with
# ROLLSIM_LAVAPIPE=1. ROLLSIM_REAL_GPU=1 never pins it.
lvp=""
for icd in /usr/share/vulkan/icd.d/lvp_icd.*.json; do
  [[ -e "$icd" ]] && { lvp="$icd"; break; }
done
if [[ -n "$lvp" ]]; then
  echo "export ROLLSIM_TEST_VK_ICD=$lvp"
  gpu=""
  for node in /dev/dri/renderD* /dev/nvidia[0-9]*; do
    [[ -e "$node" ]] && { gpu="$node"; break; }
  done
  if [[ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}${ROLLSIM_REAL_GPU:-}" ]] &&
     [[ -z "$gpu" || -n "${ROLLSIM_LAVAPIPE:-}" ]]; then
    echo "export VK_DRIVER_FILES=$lvp"
  fi
fi
