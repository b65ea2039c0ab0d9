"""The paper's particles: path consistency across speeds and speed control."""
from loom_report import Command, expected_line, table

TITLE = "Paper: particles (2-D)"
ABOUT = """
The paper's second experiment: 14 particles driven to a target past a circular obstacle, each at
two desired speeds (v_d = 2 and 4), with the geometric and the Lagrangian fabric and two obstacle
metrics (position-only, velocity-gated). The path spread is, per particle, the Hausdorff distance
between its two paths; mean and max over the particles. Then speed control at v_d = 2.5 against
basic damping (beta = 4): the time to 90 % of v_d, and how closely the speed holds v_d after the
rise (from the first time the speed comes within 2 % of v_d until the damping region near the
target), judged against +-10 %.
"""
COMMANDS = {"particles": Command(["{bin}/loom-paper", "particles", "--json"], targets=["loom-paper"])}


def pct(x):
    return "never" if x is None else f"{100 * x:.1f} %"


def secs(x):
    return "never" if x is None else f"{x:.2f} s"


def render(r):
    d = r["particles"]
    rows = [[s["fabric"], s["obstacle_metric"].replace("_", "-"), f"{s['mean_m']:.2f} m", f"{s['max_m']:.2f} m"]
            for s in d["path_spread"]]
    out = table(["fabric", "obstacle metric", "path spread, mean", "max"], rows, "llrr")
    sc, bd = d["speed_control"], d["basic_damping"]["profile"]
    out += "\n" + table(["strategy", "90 % of v_d after", "within 2 % of v_d after", "largest |v/v_d - 1| after the rise"], [
        [f"speed control, v_d = {sc['v_d']:g}", secs(sc["t_reach_s"]), secs(sc.get("t_rise_end_s")), pct(sc["hold_band"])],
        [f"basic damping, beta = {d['basic_damping']['beta']:g}", secs(bd["t_reach_s"]), secs(bd.get("t_rise_end_s")),
         pct(bd["hold_band"])]], "lrrr")
    return out + expected_line(d["expected"])


def summary(r):
    d = r["particles"]
    sp = {(s["fabric"], s["obstacle_metric"]): s["mean_m"] for s in d["path_spread"]}
    sc = d["speed_control"]
    return ("paper, particles: path spread between v_d = 2 and 4 (position-only / gated metric); speed control",
            f"geometric {sp[('geometric', 'position_only')]:.2f} / {sp[('geometric', 'velocity_gated')]:.2f} m; "
            f"90 % of v_d in {sc['t_reach_s']:.2f} s, then within {100 * sc['hold_band']:.1f} %",
            f"Lagrangian {sp[('lagrangian', 'position_only')]:.2f} / {sp[('lagrangian', 'velocity_gated')]:.2f} m; "
            f"goal +-{100 * sc.get('hold_band_limit', 0.1):.0f} %")
