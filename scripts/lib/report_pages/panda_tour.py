"""loom-panda's default tour at six execution speeds, in lockstep against the simulated arm."""
import re

from loom_report import Command, table

TITLE = "Panda controller: the default tour at six speeds"
SPEEDS = ["0.5", "0.6", "1.0", "1.5", "2.0", "2.5"]
ABOUT = """
`loom-panda --virtual` runs the whole controller (NMT and SDO start-up, CiA 402 enable, the
three-layer cubby fabric, the motion generator, the supervisor) against the simulated arm and its
virtual drives on the in-process virtual bus, in lockstep: exactly reproducible. The default tour
visits front-mid-left, left-high, front-low-center, front-mid-center and left-low, each target
given up after 20 s. "Clearance" is the smallest distance between the fabric's spheres covering
Franka's collision capsules (they lie at most 5 mm outside them) and the cubby walls; negative
means a covering sphere entered a wall. "Simulator contacts" is the simulator's own check of the
capsules against the walls (sim/scene), independent of the fabric. The ratios are the largest
commanded velocity, acceleration and jerk over the Panda's limits (the motion generator keeps
0.9 of them; the supervisor stops at 1).
"""
COMMANDS = {
    f"v{v}": Command(["{bin}/loom-panda", "--virtual", "--speed", v, "--json"], targets=["loom-panda"],
                     exit_ok=(0, 1, 4))
    for v in SPEEDS
}


def ratios(text):
    m = re.search(r"trajectory: max velocity (\d+) %, acceleration (\d+) %, jerk (\d+) %", text)
    return [f"{int(x) / 100:.2f}" for x in m.groups()] if m else ["-", "-", "-"]


def render(r):
    rows = []
    for v in SPEEDS:
        d = r[f"v{v}"]
        contacts = len(re.findall(r"CONTACT t = ", d["_stdout"]))
        rows.append([v, d["outcome"], f"{d['reached']} / {d['targets']}", f"{1000 * d['min_clearance_m']:.1f} mm",
                     contacts] + ratios(d["_stdout"]) + [f"{sum(d['time_per_target_s']):.1f} s"])
    return table(["v_d (m/s)", "outcome", "reached", "clearance", "simulator contacts", "velocity", "acceleration",
                  "jerk", "time on the targets"], rows, "llrrrrrrr")


def summary(r):
    reached = sum(r[f"v{v}"]["reached"] for v in SPEEDS)
    targets = sum(r[f"v{v}"]["targets"] for v in SPEEDS)
    contacts = sum(len(re.findall(r"CONTACT t = ", r[f"v{v}"]["_stdout"])) for v in SPEEDS)
    clear = [1000 * r[f"v{v}"]["min_clearance_m"] for v in SPEEDS]
    return (f"loom-panda's tour at {len(SPEEDS)} speeds, {SPEEDS[0]}-{SPEEDS[-1]} m/s, against the simulated arm",
            f"{reached} of {targets} targets, {contacts} simulator contacts",
            f"covering-sphere clearance {min(clear):.1f} to {max(clear):.1f} mm")
