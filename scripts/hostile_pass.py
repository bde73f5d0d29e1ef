#!/usr/bin/env python3
"""A hostile user's pass over every rollsim subcommand (issue 20).

Runs the binary on well over 1000 bad or odd inputs, each with a time limit,
and sorts the outcomes: a panic or abort (exit 101 or a signal), a hang (the
time limit), an error without a message on its first line, and every exit 0
(printed for review: a valid request is fine, a wrong result is not).

    scripts/hostile_pass.py [--bin target/debug/rollsim] [--jobs 2] [--timeout 60]

Exit status 1 when any panic, hang or message-less error was found.
"""
import argparse
import concurrent.futures as cf
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SC = "scenarios/pylon_course.toml"
SC_RAC = "scenarios/pylon_course_rac_discrete.toml"
SHORT = ["--set", "end.t_max=0.3"]

BAD_NUMBERS = ["-1", "0", "-0.001", "nan", "inf", "-inf", "1e300", "-1e300", "abc", "", "1e-12", "0x10", "1,5"]
KEYS = [
    "vehicle.h", "vehicle.m2", "vehicle.j_z", "vehicle.c_phi", "vehicle.preset", "vehicle.actuator_order",
    "vehicle.mu0", "road.lanes", "road.lane_width", "road.length", "pylons.layout", "pylons.spacing",
    "initial.speed_kmh", "initial.lane", "initial.y", "driver.kind", "driver.preset", "driver.file",
    "controller.kind", "controller.epsilon", "controller.sample_period", "controller.horizon",
    "controller.u_bound", "controller.lift_margin", "sim.dt", "sim.telemetry_every", "end.t_max", "name",
    "vehicle.hh", "bogus.key", "plant.h", "vehicle", "a.b.c",
]
VALUES = ["0", "-1", "-5", "1e300", "-1e300", "nan", "inf", "1e-9", "true", "bogus", '""', "../../x", "[1,2]",
          "18446744073709551616", "0.5", "2"]


def cases(tmp):
    out = os.path.join(tmp, "out")
    c = []
    add = lambda *args: c.append(list(args))
    # run: every --set key × value on a scenario with and without a controller
    for k, v in itertools.product(KEYS, VALUES):
        add("run", SC, "--set", f"{k}={v}", "--set", "end.t_max=0.3", "--out", out, "--quiet")
    for k, v in itertools.product(["controller.epsilon", "controller.kind", "controller.sample_period"], VALUES):
        add("run", SC_RAC, "--set", f"{k}={v}", "--set", "end.t_max=0.3", "--out", out, "--quiet")
    for x in BAD_NUMBERS:
        add("run", SC, "--dt", x, "--out", out)
        add("run", SC, "--epsilon", x, "--out", out)
        add("run", SC, "--controller", "rac-discrete", "--epsilon", x, "--out", out)
    for k in ["bogus", "", "RAC-DISCRETE", "rac_discrete", "auto"]:
        add("run", SC, "--controller", k, "--out", out)
    for f in ["/dev/zero", "/nonexistent.toml", "/", tmp, "README.md", "Cargo.lock", "assets"]:
        add("run", f, "--out", out)
    names = ["../../x", "/tmp/x", "", ".", "..", "a/b", "-x", "x" * 300, "ok name", "naïve"]
    for i, n in enumerate(names):
        p = os.path.join(tmp, f"name{i}.toml")
        with open(p, "w") as f:
            f.write(f"name = {json.dumps(n)}\n[vehicle]\n[end]\nt_max = 0.3\n")
        add("run", p)
    texts = ["", "[vehicle", "[vehicle]\nh = ", "[vehicle]\nh = 1e400\n", "\x00\x01\x02", "[vehicle]\n[vehicle]\n",
             "[vehicle]\n[controller]\nkind = \"none\"\nepsilon = 0.1\n", "[vehicle]\n[road]\nlanes = 1\n",
             "[vehicle]\n[initial]\nlane = 1\ny = 0.5\n", "[vehicle]\n[driver]\nkind = \"profile\"\n",
             "[vehicle]\n[sim]\ndt = 0.0011\n[controller]\nkind = \"rac-discrete\"\nsample_period = 0.01\n"]
    for i, t in enumerate(texts):
        p = os.path.join(tmp, f"text{i}.toml")
        with open(p, "w") as f:
            f.write(t)
        add("run", p, "--out", out)
    add("run", "--from-summary", "/nonexistent.json")
    add("run", "--from-summary", "README.md")
    add("run", SC, "--from-summary", "x.json")
    # sweep
    sw = os.path.join(tmp, "sweep")
    for s in ["vehicle.h=1:0:1", "vehicle.h=0:1:0", "vehicle.h=0:1:-1", "vehicle.h=a:b:c", "vehicle.h=0:1e9:1e-9",
              "vehicle.h=", "=1", "vehicle.h=1,1", "controller.kind=none,rac-discrete", "vehicle.h=nan:1:0.5",
              "vehicle.h=1.5,2", "bogus.key=1,2"]:
        add("sweep", SC, "--set", s, *SHORT[:0], "--out", sw)
    for j in ["0", "-1", "100000", "x", "3"]:
        add("sweep", SC, "--set", "vehicle.h=1.5,2", "--jobs", j, "--out", sw)
    for sh in ["0/2", "3/2", "1/0", "x", "1/1", "2/2"]:
        add("sweep", SC, "--set", "end.t_max=0.3,0.4", "--shard", sh, "--out", sw)
    for ctl in ["bogus", "none,none", "", "rac-discrete,rac-backup"]:
        add("sweep", SC, "--set", "end.t_max=0.3,0.4", "--controller", ctl, "--out", sw)
    for x in BAD_NUMBERS:
        add("sweep", SC, "--set", "end.t_max=0.3", "--dt", x, "--out", sw)
        add("sweep", SC, "--set", "end.t_max=0.3", "--epsilon", x, "--controller", "rac-discrete", "--out", sw)
    add("sweep", SC, "--set", "end.t_max=0.3", "--epsilon", "0.2", "--out", sw)
    # design
    for a in [["--samples", x] for x in BAD_NUMBERS] + [["--adversarial", x] for x in ["0", "-1", "1e9", "x", "100001"]] \
            + [["--epsilons", x] for x in ["-1", "2", "0", "nan", "a"]] \
            + [["--backup-epsilon", x] for x in BAD_NUMBERS] + [["--continuous-epsilon", x] for x in BAD_NUMBERS] \
            + [["--predictive-epsilon", x] for x in BAD_NUMBERS] \
            + [["--actuator-order", x] for x in ["0", "1", "4", "x"]] + [["--preset", "bogus"]] \
            + [["--controller", x] for x in ["bogus", "rac-backup", "none"]] \
            + [["--sample-period", x] for x in BAD_NUMBERS] + [["--error-box", x] for x in BAD_NUMBERS] \
            + [["--preset", "truck", "--set", "vehicle.h=2"], ["--preset", "truck", "--set", "vehicle.h=-1"],
               ["--preset", "truck", "--actuator-order", "2"], [SC, "--preset", "truck"],
               ["--adversarial", "2", "--export", "99", os.path.join(tmp, "exp")],
               ["--adversarial", "2", "--shard", "1/2"], ["--adversarial", "2", "--out", "/proc/x"],
               ["--adversarial", "2", "--duration", "-1"], ["--adversarial", "2", "--delay", "1000"],
               ["--adversarial", "2", "--backup-lift-margins", "0.5"], ["--adversarial", "2", SC]]:
        add("design", *a, "--samples", "200") if "--samples" not in a else add("design", *a)
    # compare-controllers
    cc = os.path.join(tmp, "cc")
    for a in [["--controllers", ""], ["--controllers", "bogus"], ["--controllers", "none,none"],
              ["--set", "vehicle.j_z=1e-9"], ["--set", "vehicle.h=-1"], ["--set", "controller.epsilon=0.2"]]:
        add("compare-controllers", SC, *a, "--set", "end.t_max=0.3", "--no-ceiling", "--out", cc)
    # plot
    bad = os.path.join(tmp, "badrun")
    os.makedirs(bad, exist_ok=True)
    with open(os.path.join(bad, "telemetry.csv"), "w") as f:
        f.write("t,x\nbanana,1\n")
    for a in [["/nonexistent"], [bad], [tmp, "--format", "bogus"], [bad, "--dpi", "0"], [bad, "--width-pt", "-1"],
              [bad, "--title", "日本語"], [bad, "--label", "a", "--label", "b"]]:
        add("plot", *a, "--out", os.path.join(tmp, "plot"))
    # render
    for a in [["--at", "-1"], ["--at", "bogus"], ["--at", "nan"], ["--size", "0x0"], ["--size", "100000x100000"],
              ["--every", "0"], ["--every", "-1"], ["--at", "1e300"], ["--camera", "bogus"]]:
        add("render", SC, *a, "--out", os.path.join(tmp, "render"))
    # replay
    rec = os.path.join(tmp, "rec")
    os.makedirs(rec, exist_ok=True)
    with open(os.path.join(rec, "recording.json"), "w") as f:
        f.write("{}")
    demo = json.load(open(os.path.join(ROOT, "examples/demo_drive/recording.json")))
    for i, edit in enumerate([("steps", 0), ("steps", -1), ("steps", 10 ** 30), ("rac_initially", "x"),
                              ("scenario_text", ""), ("controller", {"kind": "bogus"}),
                              ("controller", {"kind": "rac-backup", "epsilon": 5})]):
        d = os.path.join(tmp, f"rec{i}")
        os.makedirs(d, exist_ok=True)
        r = dict(demo)
        r[edit[0]] = edit[1]
        with open(os.path.join(d, "recording.json"), "w") as f:
            json.dump(r, f)
        add("replay", d)
    for a in [["/nonexistent"], [rec], ["examples/demo_drive", "--rac", "bogus"],
              ["examples/demo_drive", "--compare", "--controller", "none", "--out", os.path.join(tmp, "cmp")],
              ["examples/demo_drive", "--compare", "--start", "bogus", "--out", os.path.join(tmp, "cmp")]]:
        add("replay", *a)
    # merge
    for a in [[], ["/nonexistent"], [rec], [bad, "--out", bad]]:
        add("merge", *a, *(["--out", os.path.join(tmp, "merged")] if "--out" not in a else []))
    # drive (argument errors only: no window here)
    for a in [["--controller", "bogus"], ["--bench", "-1"], ["--size", "0x0"], ["--max-fps", "-5"],
              ["--scripted-input=bogus"], ["/nonexistent.toml"]]:
        add("drive", *a)
    return c


def run(bin_, args, timeout):
    try:
        p = subprocess.run([bin_, *args], cwd=ROOT, capture_output=True, timeout=timeout,
                           env={**os.environ, "DISPLAY": "", "WAYLAND_DISPLAY": ""})
    except subprocess.TimeoutExpired:
        return args, "hang", ""
    err = p.stderr.decode(errors="replace")
    first = err.strip().splitlines()[0] if err.strip() else ""
    if p.returncode < 0 or p.returncode == 101 or "panicked" in err:
        return args, "panic", err[-400:]
    if p.returncode == 0:
        return args, "exit0", p.stdout.decode(errors="replace")[:200].replace("\n", " ")
    if not first:
        return args, "silent", ""
    return args, "refused", first[:200]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/debug/rollsim"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=60)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="rollsim-hostile-")
    try:
        cs = cases(tmp)
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            results = list(ex.map(lambda c: run(a.bin, c, a.timeout), cs))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    counts = {}
    for args, kind, msg in results:
        counts[kind] = counts.get(kind, 0) + 1
    print(f"{len(results)} inputs: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    for kind in ["panic", "hang", "silent", "exit0"]:
        for args, k, msg in results:
            if k == kind:
                shown = " ".join(x if len(x) < 60 else x[:57] + "..." for x in args).replace(tmp, "$TMP")
                print(f"{kind}: rollsim {shown}\n    {msg.replace(tmp, '$TMP')}")
    bad = sum(counts.get(k, 0) for k in ["panic", "hang", "silent"])
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
