#!/usr/bin/env bash
# The Python package's tests (crates/rollsim-py): creates a virtual
# environment under target/, installs maturin, numpy, gymnasium, pytest, moviepy (and
# pandas if it can), builds and installs rollsim into it (maturin develop
# --release), builds the CLI the tests compare against, and runs pytest.
# Environment: PYTHON (default python3), ROLLSIM_VENV (default target/python-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}
venv=${ROLLSIM_VENV:-target/python-venv}
missing() { echo "test-python.sh: $*" >&2; exit 1; }
# The package renders off screen (wgpu): Mesa's Vulkan/GL drivers, checked
# or installed like scripts/test.sh does; its pytest renders on lavapipe.
deps_env=$(scripts/deps.sh) || missing "Debian packages missing (see above)"
eval "$deps_env"
if [[ -n "${ROLLSIM_TEST_VK_ICD:-}" ]]; then export VK_DRIVER_FILES="$ROLLSIM_TEST_VK_ICD"; fi

command -v "$py" >/dev/null || missing "needs Python 3.9 or newer ($py not found): apt-get install python3 python3-venv"
"$py" -c 'import sys; sys.exit(sys.version_info < (3, 9))' || missing "needs Python 3.9 or newer, $("$py" --version 2>&1) found"
if [[ ! -x "$venv/bin/python" ]]; then
  "$py" -m venv "$venv" || missing "\`$py -m venv\` failed: apt-get install python3-venv"
fi
# shellcheck disable=SC1091
source "$venv/bin/activate"
if ! python -c 'import maturin, numpy, gymnasium, pytest, moviepy' 2>/dev/null; then
  python -m pip install -q --disable-pip-version-check 'maturin>=1.5,<2' numpy gymnasium pytest moviepy ||
    missing "pip could not install maturin, numpy, gymnasium, pytest and moviepy (RecordVideo's MP4 writer) into $venv (no network or no PyPI mirror?)"
fi
python -c 'import pandas' 2>/dev/null ||
  python -m pip install -q --disable-pip-version-check pandas 2>/dev/null ||
  echo "test-python.sh: pandas not installed: the Run.to_pandas test is skipped" >&2

cargo build --bin rollsim --locked  # the CLI the tests compare against
(cd crates/rollsim-py && CARGO_TARGET_DIR="$PWD/../../target/python" maturin develop --release --locked -q)
ROLLSIM_CLI="$PWD/target/debug/rollsim" python -m pytest crates/rollsim-py/tests -q "$@"
