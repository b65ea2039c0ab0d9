"""The paper's planar arm: geometric vs Lagrangian fabric, three cases and a random family."""
from loom_report import Command, expected_line, table

TITLE = "Paper: planar arm (3 DoF)"
ABOUT = """
The paper's first experiment: a 3-DoF planar arm reaching a target among circular obstacles, with
the geometric fabric (HD2 terms, speed control) and the Lagrangian one built from the same
potentials. Three fixed cases, then a seeded family of 100 random targets with obstacles, in the
region the default configuration covers, and the same over the full joint box (targets past the
base joint's +-pi cut are local minima of the task itself: sim/programs/paper/README.md).
Expected, as in the paper: the geometric fabric reaches every case within 1 cm, the Lagrangian
one misses (> 5 cm), and the geometric one reaches at least 99 % of the random family.
"""
COMMANDS = {"planar": Command(["{bin}/loom-paper", "planar", "--json"], targets=["loom-paper"])}


def render(r):
    d = r["planar"]
    by_case = {}
    for c in d["cases"]:
        by_case.setdefault(c["case"], {})[c["fabric"]] = c
    rows = [[k, f"{1000 * v['geometric']['final_error_m']:.1f} mm", f"{1000 * v['lagrangian']['final_error_m']:.0f} mm"]
            for k, v in sorted(by_case.items())]
    out = table(["case", "geometric: final distance to the target", "Lagrangian"], rows, "lrr")
    rnd, full = d["random"], d["random_full_box"]
    out += "\n" + table(["random family (100 targets)", "geometric reaches", "Lagrangian reaches"], [
        ["region the default configuration covers", f"{100 * rnd['geometric_success']:.0f} %",
         f"{100 * rnd['lagrangian_success']:.0f} %"],
        ["full joint box", f"{100 * full['geometric_success']:.0f} %", f"{100 * full['lagrangian_success']:.0f} %"]],
        "lrr")
    return out + expected_line(d["expected"])


def summary(r):
    d = r["planar"]
    g = [c["final_error_m"] for c in d["cases"] if c["fabric"] == "geometric"]
    l = [c["final_error_m"] for c in d["cases"] if c["fabric"] == "lagrangian"]
    return ("paper, planar arm: final distance to the target, 3 cases; random family of 100",
            f"geometric {1000 * max(g):.1f} mm at most; {100 * d['random']['geometric_success']:.0f} % reached",
            f"Lagrangian {1000 * min(l):.0f}-{1000 * max(l):.0f} mm; "
            f"{100 * d['random']['lagrangian_success']:.0f} %")
