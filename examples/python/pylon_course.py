"""The paper's pylon course with and without the RAC, from Python (notebook style).

Runs scenarios/pylon_course.toml (no controller: the truck lifts its wheels and
rolls over) and the same drive with the paper's discrete RAC, then plots the
rollover coefficient R with the ±(1 − ε) lines (matplotlib, if installed;
otherwise prints the figures).

    python examples/python/pylon_course.py [--out fig.png]
"""

import sys
from pathlib import Path


import rollsim

ROOT = Path(__file__).resolve().parents[2]

# %% Run both.
course = rollsim.Scenario.load(ROOT / "scenarios" / "pylon_course.toml")
runs = {
    "no controller": rollsim.run(course),
    "rac-discrete, ε = 0.1": rollsim.run(course, controller={"kind": "rac-discrete", "epsilon": 0.1}),
}
for label, run in runs.items():
    s = run.summary
    print(
        f"{label:>22}: max |R| = {s['max_abs_r']:.3f}, wheel lift: {s['wheel_lift']}, "
        f"rolled over: {s['rolled_over']}, override {100 * s['override_fraction']:.1f} % "
        f"({s['override_episodes']} episodes), {s['wall_time_s'] * 1e3:.0f} ms wall"
    )

# %% Plot R over x.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: pip install matplotlib for the plot")
    sys.exit(0)

fig, ax = plt.subplots(figsize=(9, 3.5))
for label, run in runs.items():
    tel = run.telemetry
    ax.plot(tel["x"], tel["rollover_coefficient"], label=label)
    over = tel["mode"] == 1
    if over.any():
        ax.plot(tel["x"][over], tel["rollover_coefficient"][over], ".", ms=2, label=f"{label}: override")
for y in (0.9, -0.9):
    ax.axhline(y, color="grey", ls="--", lw=0.8)
ax.set_xlabel("x [m]")
ax.set_ylabel("R")
ax.set_ylim(-1.05, 1.05)
ax.legend(loc="lower left", fontsize=8)
ax.set_title("Pylon course, h = 1.8 m, 80 km/h")
out = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else Path("pylon_course_R.png")
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
