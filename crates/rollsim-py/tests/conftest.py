"""Shared fixtures: the repository, its scenarios and the `rollsim` CLI to compare against."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
SCENARIOS = REPO / "scenarios"


def _find_cli() -> Path:
    env = os.environ.get("ROLLSIM_CLI")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "rollsim"
        if p.exists():
            return p
    found = shutil.which("rollsim")
    if found:
        return Path(found)
    raise RuntimeError(
        "the rollsim CLI is needed to compare against: build it with "
        "`cargo build --bin rollsim` (or set ROLLSIM_CLI)"
    )


@pytest.fixture(scope="session")
def cli() -> Path:
    return _find_cli()


class CliRun:
    """The files `rollsim run` wrote."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.csv = (out / "telemetry.csv").read_bytes()
        self.summary = json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="session")
def cli_run(cli, tmp_path_factory):
    """`cli_run(path)` runs `rollsim run path --quiet` once per path and returns its files."""
    cache: dict[str, CliRun] = {}

    def go(path: Path) -> CliRun:
        key = str(path)
        if key not in cache:
            out = tmp_path_factory.mktemp("cli")
            subprocess.run(
                [str(cli), "run", str(path), "--out", str(out), "--quiet"],
                check=True,
                cwd=REPO,
                capture_output=True,
            )
            cache[key] = CliRun(out)
        return cache[key]

    return go


def cli_error(cli: Path, path: Path) -> str:
    """The message `rollsim run` prints for a scenario that fails (without `Error: `)."""
    p = subprocess.run(
        [str(cli), "run", str(path), "--out", str(path.parent / "out"), "--quiet"],
        cwd=REPO,
        capture_output=True,
        text=True,
        env={**os.environ, "RUST_BACKTRACE": "0", "RUST_LIB_BACKTRACE": "0"},
    )
    assert p.returncode != 0, f"the CLI accepted {path}"
    text = p.stderr.strip()
    assert text.startswith("Error: "), text
    return text[len("Error: ") :]


def without_wall_time(summary: dict) -> dict:
    """A summary's metrics without its wall-clock time (the only figure that
    differs between runs) and without the `provenance` record that the CLI's
    `summary.json` adds (version, git commit, the resolved scenario)."""
    s = dict(summary)
    s.pop("wall_time_s")
    s.pop("provenance", None)
    return s
