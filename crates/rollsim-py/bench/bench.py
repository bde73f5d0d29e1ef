"""Wall-time figures of the Python package against the CLI (the README's Python section).

    python crates/rollsim-py/bench/bench.py [--cli target/release/rollsim] [--repeat 15]

1. The pylon course: `rollsim run SCENARIO --quiet` (process start, load, run,
   telemetry.csv + summary.json written) against `rollsim.run(SCENARIO)` in
   process, `rollsim.run` + `Run.write` (the same files), and a whole
   `python -c 'import rollsim; rollsim.run(...)'` process.
2. A Python controller's per-call overhead: the course with a controller
   that returns None every physics step (1 ms sample period) against no controller.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rollsim

ROOT = Path(__file__).resolve().parents[3]


def median_time(f, repeat: int) -> tuple[float, float, float]:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), max(ts)


def fmt(name: str, t: tuple[float, float, float]) -> str:
    return f"{name:<58} median {t[0] * 1e3:7.1f} ms  (min {t[1] * 1e3:.1f}, max {t[2] * 1e3:.1f})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "rollsim"))
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    n = args.repeat
    out = Path(tempfile.mkdtemp())
    for name in ("pylon_course_rac_discrete.toml", "pylon_course.toml"):
        sc = ROOT / "scenarios" / name
        print(f"== {name}")
        cli = median_time(
            lambda: subprocess.run(
                [args.cli, "run", str(sc), "--quiet", "--out", str(out / "cli")], check=True,
                stdout=subprocess.DEVNULL,
            ),
            n,
        )
        print(fmt("CLI `rollsim run --quiet` (process)", cli))
        inproc = median_time(lambda: rollsim.run(sc), n)
        print(fmt("rollsim.run(path)", inproc) + f"  = {inproc[0] / cli[0]:.2f}x CLI")
        write = median_time(lambda: rollsim.run(sc).write(out / "py"), n)
        print(fmt("rollsim.run(path).write(dir) (the CLI's files)", write) + f"  = {write[0] / cli[0]:.2f}x CLI")
        proc = median_time(
            lambda: subprocess.run(
                [sys.executable, "-c", f"import rollsim; rollsim.run({str(sc)!r}).write({str(out / 'pp')!r})"],
                check=True,
            ),
            n,
        )
        print(fmt("python -c 'import rollsim; rollsim.run(..).write(..)'", proc) + f"  = {proc[0] / cli[0]:.2f}x CLI")
        imp = median_time(lambda: subprocess.run([sys.executable, "-c", "import rollsim"], check=True), n)
        print(fmt("python -c 'import rollsim' (start-up alone)", imp))

    print("== Python controller overhead, pylon_course.toml, 1 ms sample period")
    sc = ROOT / "scenarios" / "pylon_course.toml"
    calls = []

    def none_ctrl(state, delta_drv):
        return None

    base = median_time(lambda: rollsim.run(sc), n)
    withpy = median_time(lambda: calls.append(rollsim.run(sc, controller=none_ctrl, sample_period=0.001)), n)
    samples = calls[-1].summary["controller_stats"]["samples"]
    per_call = (withpy[0] - base[0]) / samples
    print(fmt("no controller", base))
    print(fmt(f"Python controller returning None ({samples} calls)", withpy))
    print(f"  overhead per call: {per_call * 1e6:.2f} µs (GIL taken, State built, call, result read)")
    sys.path.insert(0, str(ROOT / "examples" / "python"))
    from python_rac import DiscreteRac

    scr = rollsim.Scenario.load(ROOT / "scenarios" / "pylon_course_rac_discrete.toml")
    rac = DiscreteRac(scr.nominal_model())
    builtin = median_time(lambda: rollsim.run(scr), n)
    py = median_time(lambda: rollsim.run(scr, controller=rac), n)
    print(fmt("built-in rac-discrete", builtin))
    print(fmt("Python DiscreteRac (examples/python/python_rac.py)", py))
    print(f"  {(py[0] - builtin[0]) / 2717 * 1e6:.2f} µs more per 10 ms sample (2717 samples)")


if __name__ == "__main__":
    main()
