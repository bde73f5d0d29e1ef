#!/usr/bin/env bash
# Checks (and, as root with apt, installs) the Debian packages rollsim needs.
# Usage: eval "$(scripts/deps.sh [--window])"   (--window adds Xvfb and the X client libraries)
# Messages go to stderr; stdout carries only `export` lines for the caller to eval.
set -euo pipefail
pkgs=(pkg-config libudev-dev mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri libgles2)
if [[ "${1:-}" == "--window" ]]; then
  pkgs+=(xvfb libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxrandr2 libxi6 x11-apps)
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
# Pin Mesa's lavapipe when no other Vulkan driver is requested (CPU rendering, deterministic).
if [[ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ]]; then
  for icd in /usr/share/vulkan/icd.d/lvp_icd.*.json; do
    [[ -e "$icd" ]] && { [[ -n "${ROLLSIM_REAL_GPU:-}" ]] || echo "export VK_DRIVER_FILES=$icd"; }
    break
  done
fi
