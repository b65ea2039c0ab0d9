"""The paper's path consistency across execution speeds (Franka, seven-cubby tour, ideal plant)."""
from loom_report import Command, table

TITLE = "Path consistency across speeds"
ABOUT = """
The paper's task: one tour through 7 cubbies at execution speeds v_d = 0.5, 0.75, 1.0, 1.5 and
2.0 m/s on the ideal plant (the fabric's own integral curves, without the arm's motion limits).
Each cell is the paper's average arc-length integral in configuration space,
L = (sum |qd_t| dt)^-1 sum c(q_t, Q) |qd_t| dt, c the distance from q_t to the other path Q (its
polyline through 10 ms samples), as the mean of both directions, in rad. The paper's table
(config_path_diff) is 0.027-0.119 rad.
"""
COMMANDS = {"speeds": Command(["{bin}/loom-paper", "speeds", "--json"], targets=["loom-paper"])}


def render(r):
    d = r["speeds"]
    sp = d["speeds_mps"]
    rows = [[f"{v:g}"] + [f"{x:.4f}" if i != j else "0" for j, x in enumerate(row)]
            for i, (v, row) in enumerate(zip(sp, d["table"]))]
    out = table(["v_d (m/s)"] + [f"{v:g}" for v in sp], rows)
    paper = d.get("paper_table")
    if paper:
        ratio = [[f"{v:g}"] + [f"{x / p:.2f}" if i != j and p > 0 else "-" for j, (x, p) in
                               enumerate(zip(row, prow))]
                 for i, (v, row, prow) in enumerate(zip(sp, d["table"], paper))]
        out += "\n\nEach cell as a multiple of the paper's:\n\n" + table(["v_d (m/s)"] + [f"{v:g}" for v in sp], ratio)
    ratios = d.get("peak_joint_speed_ratio_per_joint")
    if ratios:
        rows = [[f"{v:g}", f"{max(x):.2f}", " ".join(f"{y:.2f}" for y in x)] for v, x in zip(sp, ratios)]
        out += ("\n\nThe fabric's own peak joint speeds, |qd_i| / the Panda's limit of joint i:\n\n" +
                table(["v_d (m/s)", "largest", "joints 1-7"], rows))
    return out


def summary(r):
    t = r["speeds"]["table"]
    off = [x for i, row in enumerate(t) for j, x in enumerate(row) if i != j]
    return ("path consistency across 5 execution speeds, configuration space (ideal plant)",
            f"{min(off):.4f}-{max(off):.4f} rad", "paper 0.027-0.119 rad")
